# A scenario file for `pointguard scenario robot_sim/scenarios/example.yaml --out DIR`.
# Every field of the format (robot_sim/include/pointguard/robot_sim/scenario_file.h); points
# are in W, which is the heel frame B at the start (x forward, y left, z up), in metres.
name: reach_across
description: the right hand reaches across the chest while the left hand points low
duration: 3.0                      # s
initial:                           # joint -> value (rad or m); the other joints start at rest
  r_elbow: -1.0
  l_elbow: -1.0
events:                            # goals by time (s); a gaze event sets where the camera aims
  - {t: 0.0, hand: right, p_W: [0.30, 0.15, 0.90]}
  - {t: 0.0, hand: left, p_W: [0.30, 0.12, 0.70]}
  - {t: 0.0, gaze: [1.0, 0.0, 0.9]}
gaze_capsules: false               # occlusion avoidance off (paper experiment 8 turns it on)
gains: {}                          # ControllerConfig overrides by name, e.g. {alpha_ca: 3.0}
# Optional: a walk (paper experiment 4) and a held object (experiment 7), for example
#   walk: {distance: 1.5, step_length: 0.2, step_period: 0.8, step_height: 0.04, start_time: 0.5}
#   object: {hand: right, a: [0.0, -0.10, -0.12], b: [0.0, 0.10, -0.12], radius: 0.03}
