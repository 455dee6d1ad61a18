{controller: {task_gain: 2, safety_filter: on}, perception: {full_frame_every: 5, gate_chi2: 9}}
