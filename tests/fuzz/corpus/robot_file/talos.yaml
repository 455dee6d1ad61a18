# TALOS as pointguard sees it (docs/robot-model.md lists every field). Paths are relative to
# this file. B is the URDF root, base_link (the pelvis); the heel joints carry it over the floor.
urdf: example-robot-data/robots/talos_data/robots/talos_reduced.urdf
srdf: example-robot-data/robots/talos_data/srdf/talos.srdf
package_paths: [.]
rest: half_sitting       # the SRDF's standing posture; its root_joint z puts B 1.019 m above the floor
# half_sitting holds the elbows 3.6 mm from the torso's enclosing capsules (inside d_a): the
# shoulders open 0.4 rad (23 deg) instead of 0.17, so the robot starts in the green zone.
rest_joints: {arm_left_2_joint: 0.4, arm_right_2_joint: -0.4}

# Walking moves B; the legs (and the grippers: pointing does not grasp) are held at rest.
locked_joints: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint, leg_left_4_joint, leg_left_5_joint,
                leg_left_6_joint, leg_right_1_joint, leg_right_2_joint, leg_right_3_joint, leg_right_4_joint,
                leg_right_5_joint, leg_right_6_joint, gripper_left_joint, gripper_right_joint]

# The task point is between the closed gripper's fingertips, 0.22 m below the wrist flange
# (the SRDF's gripper frame sits 0.13 m below the gripper base, itself 0.0925 m below arm_*_7).
# Collision avoidance moves the 3 shoulder joints and the elbow, as the paper's ASIMO.
hands:
  right: {link: arm_right_7_link, tip_xyz: [0, 0, -0.22],
          avoidance_joints: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint]}
  left:  {link: arm_left_7_link, tip_xyz: [0, 0, -0.22],
          avoidance_joints: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint]}

# The head's RGB-D sensor (x forward); rpy turns it into an optical frame (z forward), as the
# URDF's own rgbd_optical_joint does. Baseline: a 12 cm stereo pair across the sensor housing.
camera: {link: rgbd_link, xyz: [0, 0, 0], rpy: [-1.5707963268, 0, -1.5707963268], baseline: 0.12}
gaze_joints: [head_1_joint, head_2_joint]   # tilt, pan
torso_links: [torso_2_link, base_link]
