# Every optional field of a robot file (docs/robot-model.md), for the fuzzer to start from.
urdf: robot.urdf
srdf: robot.srdf
package_paths: [., meshes]
rest: {shoulder_r: 0.2, shoulder_l: -0.2, elbow_r: 0.5}
rest_joints: {elbow_l: 0.5}
locked_joints: [hip_r, hip_l]
hands:
  right: {link: hand_r, tip_xyz: [0, 0, -0.1], avoidance_joints: [shoulder_r, elbow_r]}
  left: {link: hand_l, tip_xyz: [0, 0, -0.1], avoidance_joints: [shoulder_l, elbow_l]}
camera: {link: head, xyz: [0.05, 0, 0.1], rpy: [-1.5707963268, 0, -1.5707963268], baseline: 0.1}
gaze_joints: []
torso_links: [torso]
parameters: {d_a: 0.05, d_b: 0.012, k: 8}
gains: {alpha_jc: 0.5, arm_mobility: 0.8}
velocity_limits: {shoulder_r: 2.0, elbow_r: 2.5}
joint_limits: {elbow_l: [-0.1, 2.4], neck: [-1, 1]}
primitives:
  torso: [{type: capsule, a: [0, 0, 0], b: [0, 0, 0.4], radius: 0.12}, {type: sphere, center: [0, 0, 0.5], radius: 0.1}]
base_height: 0.95
collision_samples: 2000
collision_seed: 7
