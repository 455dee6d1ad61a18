# An ASIMO-size humanoid for collision-avoiding whole-body pointing, after Sugiura et al.,
# "Real-Time Collision Avoidance with Whole Body Motion Control for Humanoid Robots".
#
# The paper gives the DOF structure (21 DOF) and the 17 collision segments but no dimensions.
# Every number below is chosen for a robot of ASIMO's published size (2005 model: height
# 1.30 m, width 0.45 m, depth 0.37 m) and proportions read off photographs; the reasoning sits
# beside each value. Units: metres, radians, seconds. Frames follow ROS REP 103 (x forward,
# y left, z up).
#
# Frames. W is the world. The heel joints (x, y, yaw) move the heel frame B over the floor:
# B is the midpoint between the feet on the floor (README, "Coordinate systems"). The 6-DOF
# virtual link moves the upper-body frame U (link torso_yaw) relative to B; U sits at the
# pelvis centre, between the hip joints. Arms and head hang off U. The legs have no
# controlled joints: their segments are fixed to B at their standing pose, and the walking
# pattern moves them at run time (CollisionWorld::SetSegmentPose).
#
# Joint fields: parent is a joint name ("" = W); origin is the joint frame in the parent
# link frame at q = 0 (xyz, then fixed-axis roll-pitch-yaw, as URDF); limits in rad or m and
# rad/s or m/s; rest is the initial configuration; centre the joint-limit cost centre
# (mid-range when absent); avoidance marks the joints collision avoidance may use (paper
# Sec. IV-A: the 3 shoulder joints and the elbow of each arm).
#
# Arm joint sign conventions (right arm; left arm mirrored in y): with the arm hanging along
# -z, shoulder_pitch < 0 raises the arm forward, shoulder_roll < 0 abducts it outward (to -y),
# shoulder_yaw rotates it about its own axis, elbow < 0 flexes the forearm forward, and
# wrist_yaw rotates the hand about the forearm axis.

name: asimo_size_humanoid
base: heel_yaw        # link whose frame is B
upper_body: torso_yaw # link whose frame is U, the end of the virtual link

parameters:
  d_a: 0.04   # paper Sec. IV-A: the yellow zone starts 4 cm apart
  d_b: 0.01   # paper Sec. IV-A: the orange zone starts 1 cm apart
  k: 10.0     # 1/s; F = k (d_a - d) is a separation speed: 0.3 m/s at d = d_b, about the
              # hand speed of a brisk reach, so avoidance outruns the arm's approach

joints:
  # --- Heel frame B on the floor: planar x, y, yaw, moved by walking only (paper Sec. IV-A).
  # Walking is unbounded in principle; +-50 m and +-8 turns are "anywhere in the lab" while
  # keeping every number finite. 0.6 m/s and 1.0 rad/s are above ASIMO's 2.7 km/h walk.
  - {name: heel_x, parent: "", type: prismatic, axis: [1, 0, 0],
     limits: {lower: -50.0, upper: 50.0, velocity: 0.8}, rest: 0.0, centre: 0.0, group: heel}
  - {name: heel_y, parent: heel_x, type: prismatic, axis: [0, 1, 0],
     limits: {lower: -50.0, upper: 50.0, velocity: 0.8}, rest: 0.0, centre: 0.0, group: heel}
  - {name: heel_yaw, parent: heel_y, type: revolute, axis: [0, 0, 1],
     limits: {lower: -50.0, upper: 50.0, velocity: 1.0}, rest: 0.0, centre: 0.0, group: heel}

  # --- Virtual link B -> U (paper: "6 DOFs to describe the virtual link between heel and upper
  # body"). U's origin is 0.60 m above the floor: ASIMO's hip joints sit at about 46 % of its
  # height, like a child's. Limits are what a biped can do with its legs without stepping:
  # shift the pelvis +-5 cm forward/back and +-4 cm sideways over the support polygon (feet
  # 0.16 m apart, 0.26 m long), crouch by up to 6 cm, lean forward 0.35 rad (20 deg) and back
  # 0.1 rad, tilt sideways +-0.1 rad and twist the pelvis +-0.35 rad.
  - {name: torso_x, parent: heel_yaw, type: prismatic, axis: [1, 0, 0], origin: {xyz: [0, 0, 0.60]},
     limits: {lower: -0.05, upper: 0.05, velocity: 0.2}, rest: 0.0, group: torso}
  - {name: torso_y, parent: torso_x, type: prismatic, axis: [0, 1, 0],
     limits: {lower: -0.04, upper: 0.04, velocity: 0.2}, rest: 0.0, group: torso}
  - {name: torso_z, parent: torso_y, type: prismatic, axis: [0, 0, 1],
     limits: {lower: -0.06, upper: 0.0, velocity: 0.2}, rest: 0.0, centre: -0.02, group: torso}
  - {name: torso_roll, parent: torso_z, type: revolute, axis: [1, 0, 0],
     limits: {lower: -0.1, upper: 0.1, velocity: 0.5}, rest: 0.0, group: torso}
  - {name: torso_pitch, parent: torso_roll, type: revolute, axis: [0, 1, 0],
     limits: {lower: -0.1, upper: 0.35, velocity: 0.5}, rest: 0.0, centre: 0.05, group: torso}
  - {name: torso_yaw, parent: torso_pitch, type: revolute, axis: [0, 0, 1],
     limits: {lower: -0.35, upper: 0.35, velocity: 0.5}, rest: 0.0, group: torso}

  # --- Head: pan then tilt (tilt > 0 looks down, REP 103 pitch). The neck pivot is 0.47 m
  # above U (1.07 m above the floor, just above the chest top), the tilt axis 8 cm higher.
  # ASIMO's head turns about +-90 deg in pan and nods about 40 deg down, 23 deg up.
  - {name: head_pan, parent: torso_yaw, type: revolute, axis: [0, 0, 1], origin: {xyz: [0, 0, 0.47]},
     limits: {lower: -1.57, upper: 1.57, velocity: 2.0}, rest: 0.0, group: head}
  - {name: head_tilt, parent: head_pan, type: revolute, axis: [0, 1, 0], origin: {xyz: [0, 0, 0.08]},
     limits: {lower: -0.4, upper: 0.7, velocity: 2.0}, rest: 0.2, centre: 0.15, group: head}

  # --- Right arm. Shoulder centre 0.40 m above U (1.00 m above the floor) and 0.17 m to the
  # side: with the 0.06 m shoulder shell that makes the 0.46 m shoulder width of ASIMO's 0.45 m.
  # Upper arm 0.23 m, forearm 0.20 m, hand tip 0.14 m past the wrist: a 0.57 m reach from the
  # shoulder, 44 % of the height, as a human's. Ranges are human-like and leave the arm able
  # to cross the body (the paper's experiment 2). Rest: arms hanging slightly forward and out,
  # elbows bent 0.5 rad, so that every checked pair starts well outside the yellow zone.
  # 2.5 rad/s is a fast but not ballistic human reaching speed.
  - {name: r_shoulder_pitch, parent: torso_yaw, type: revolute, axis: [0, 1, 0], origin: {xyz: [0, -0.17, 0.40]},
     limits: {lower: -3.0, upper: 1.0, velocity: 2.5}, rest: -0.2, centre: -0.4, group: right_arm, avoidance: true}
  - {name: r_shoulder_roll, parent: r_shoulder_pitch, type: revolute, axis: [1, 0, 0],
     limits: {lower: -1.6, upper: 0.4, velocity: 2.5}, rest: -0.15, centre: -0.3, group: right_arm, avoidance: true}
  - {name: r_shoulder_yaw, parent: r_shoulder_roll, type: revolute, axis: [0, 0, 1],
     limits: {lower: -1.6, upper: 1.6, velocity: 2.5}, rest: 0.0, group: right_arm, avoidance: true}
  - {name: r_elbow, parent: r_shoulder_yaw, type: revolute, axis: [0, 1, 0], origin: {xyz: [0, 0, -0.23]},
     limits: {lower: -2.5, upper: 0.0, velocity: 2.5}, rest: -0.5, centre: -1.0, group: right_arm, avoidance: true}
  - {name: r_wrist_yaw, parent: r_elbow, type: revolute, axis: [0, 0, 1], origin: {xyz: [0, 0, -0.20]},
     limits: {lower: -1.6, upper: 1.6, velocity: 2.5}, rest: 0.0, group: right_arm}

  # --- Left arm: the right arm mirrored in the sagittal plane (y -> -y, so roll limits and
  # rest swap sign; pitch, yaw axes keep their sense about the same world axes).
  - {name: l_shoulder_pitch, parent: torso_yaw, type: revolute, axis: [0, 1, 0], origin: {xyz: [0, 0.17, 0.40]},
     limits: {lower: -3.0, upper: 1.0, velocity: 2.5}, rest: -0.2, centre: -0.4, group: left_arm, avoidance: true}
  - {name: l_shoulder_roll, parent: l_shoulder_pitch, type: revolute, axis: [1, 0, 0],
     limits: {lower: -0.4, upper: 1.6, velocity: 2.5}, rest: 0.15, centre: 0.3, group: left_arm, avoidance: true}
  - {name: l_shoulder_yaw, parent: l_shoulder_roll, type: revolute, axis: [0, 0, 1],
     limits: {lower: -1.6, upper: 1.6, velocity: 2.5}, rest: 0.0, group: left_arm, avoidance: true}
  - {name: l_elbow, parent: l_shoulder_yaw, type: revolute, axis: [0, 1, 0], origin: {xyz: [0, 0, -0.23]},
     limits: {lower: -2.5, upper: 0.0, velocity: 2.5}, rest: -0.5, centre: -1.0, group: left_arm, avoidance: true}
  - {name: l_wrist_yaw, parent: l_elbow, type: revolute, axis: [0, 0, 1], origin: {xyz: [0, 0, -0.20]},
     limits: {lower: -1.6, upper: 1.6, velocity: 2.5}, rest: 0.0, group: left_arm}

# The 17 segments of the paper's Fig. 1, each in its parent link's frame.
segments:
  # Head: ASIMO's helmet is about 0.25 m across; a 0.12 m sphere centred 3 cm above the tilt
  # axis puts the top of the head at 1.07 + 0.08 + 0.03 + 0.12 = 1.30 m, ASIMO's height.
  - name: head
    parent: head_tilt
    primitives:
      - {type: sphere, center: [0.0, 0.0, 0.03], radius: 0.12}

  # Chest, 0.84-1.07 m above the floor: a front capsule 0.32 m wide (y +-0.05 plus the 0.11
  # radius, leaving room inside the shoulder shells for the upper arms to hang) and the
  # backpack (ASIMO's battery pack), which brings the depth to 0.34 m of ASIMO's 0.37 m.
  - name: chest
    parent: torso_yaw
    primitives:
      - {type: capsule, a: [0.0, -0.05, 0.36], b: [0.0, 0.05, 0.36], radius: 0.11}
      - {type: capsule, a: [-0.12, -0.06, 0.34], b: [-0.12, 0.06, 0.34], radius: 0.10}

  # Body (abdomen and pelvis), 0.50-0.83 m above the floor: a vertical abdomen capsule and a
  # transverse pelvis capsule spanning the hip joints (0.32 m wide, as ASIMO's hips).
  - name: body
    parent: torso_yaw
    primitives:
      - {type: capsule, a: [0.0, 0.0, 0.09], b: [0.0, 0.0, 0.13], radius: 0.10}
      - {type: capsule, a: [0.0, -0.06, 0.0], b: [0.0, 0.06, 0.0], radius: 0.10}

  # Shoulder shells, fixed to the upper body: spheres about the shoulder centres.
  - name: r_shoulder
    parent: torso_yaw
    primitives:
      - {type: sphere, center: [0.0, -0.17, 0.40], radius: 0.06}
  - name: l_shoulder
    parent: torso_yaw
    primitives:
      - {type: sphere, center: [0.0, 0.17, 0.40], radius: 0.06}

  # Upper arms: from below the shoulder shell to the elbow, 5 cm thick radius (ASIMO's arm
  # covers are about 0.1 m across).
  - name: r_upper_arm
    parent: r_shoulder_yaw
    primitives:
      - {type: capsule, a: [0.0, 0.0, -0.05], b: [0.0, 0.0, -0.23], radius: 0.05}
  - name: l_upper_arm
    parent: l_shoulder_yaw
    primitives:
      - {type: capsule, a: [0.0, 0.0, -0.05], b: [0.0, 0.0, -0.23], radius: 0.05}

  # Forearms: elbow to wrist, slightly thinner than the upper arm.
  - name: r_forearm
    parent: r_elbow
    primitives:
      - {type: capsule, a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.20], radius: 0.045}
  - name: l_forearm
    parent: l_elbow
    primitives:
      - {type: capsule, a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.20], radius: 0.045}

  # Hands: wrist to finger tips, 0.14 m long in all (0.07 m axis plus two 0.04 m caps, 3 cm of
  # which overlap the forearm's end cap), 8 cm across.
  - name: r_hand
    parent: r_wrist_yaw
    primitives:
      - {type: capsule, a: [0.0, 0.0, -0.03], b: [0.0, 0.0, -0.10], radius: 0.04}
  - name: l_hand
    parent: l_wrist_yaw
    primitives:
      - {type: capsule, a: [0.0, 0.0, -0.03], b: [0.0, 0.0, -0.10], radius: 0.04}

  # Legs, fixed to B at the standing pose (hips 0.16 m apart, knees at 0.32 m, ankles at
  # 0.09 m). The walking pattern moves them at run time.
  - name: r_thigh
    parent: heel_yaw
    primitives:
      - {type: capsule, a: [0.0, -0.08, 0.56], b: [0.0, -0.08, 0.33], radius: 0.075}
  - name: l_thigh
    parent: heel_yaw
    primitives:
      - {type: capsule, a: [0.0, 0.08, 0.56], b: [0.0, 0.08, 0.33], radius: 0.075}
  - name: r_lower_leg
    parent: heel_yaw
    primitives:
      - {type: capsule, a: [0.0, -0.08, 0.30], b: [0.0, -0.08, 0.12], radius: 0.06}
  - name: l_lower_leg
    parent: heel_yaw
    primitives:
      - {type: capsule, a: [0.0, 0.08, 0.30], b: [0.0, 0.08, 0.12], radius: 0.06}
  # Feet: 0.26 m long (heel at x = -0.095, toe at 0.165), 9 cm high and wide, on the floor.
  - name: r_foot
    parent: heel_yaw
    primitives:
      - {type: capsule, a: [-0.05, -0.08, 0.045], b: [0.12, -0.08, 0.045], radius: 0.045}
  - name: l_foot
    parent: heel_yaw
    primitives:
      - {type: capsule, a: [-0.05, 0.08, 0.045], b: [0.12, 0.08, 0.045], radius: 0.045}

# Named body-fixed points.
points:
  # Hand tips: the task points the hands point and reach with (the end of the hand capsule).
  - {name: r_hand_tip, parent: r_wrist_yaw, xyz: [0.0, 0.0, -0.14]}
  - {name: l_hand_tip, parent: l_wrist_yaw, xyz: [0.0, 0.0, -0.14]}
  # Midpoint between the stereo cameras behind ASIMO's visor: the origin of gaze lines.
  - {name: camera, parent: head_tilt, xyz: [0.09, 0.0, 0.04]}

collision_pairs:
  # paper: the 28 pairs below; all_non_adjacent: every pair of segments that can move
  # relative to each other and do not touch at rest.
  mode: paper
  # The paper (Sec. IV-A): R Forearm and R Hand against Head, L Shoulder, L Upper Arm,
  # L Forearm, L Hand, Chest, Body and R Thigh; the same for the left arm. The arm segment
  # comes first, so that p_1 of Eq. 2 lies on the moving limb.
  pairs:
    - [r_forearm, head]
    - [r_forearm, l_shoulder]
    - [r_forearm, l_upper_arm]
    - [r_forearm, l_forearm]
    - [r_forearm, l_hand]
    - [r_forearm, chest]
    - [r_forearm, body]
    - [r_forearm, r_thigh]
    - [r_hand, head]
    - [r_hand, l_shoulder]
    - [r_hand, l_upper_arm]
    - [r_hand, l_forearm]
    - [r_hand, l_hand]
    - [r_hand, chest]
    - [r_hand, body]
    - [r_hand, r_thigh]
    - [l_forearm, head]
    - [l_forearm, r_shoulder]
    - [l_forearm, r_upper_arm]
    - [l_forearm, chest]
    - [l_forearm, body]
    - [l_forearm, l_thigh]
    - [l_hand, head]
    - [l_hand, r_shoulder]
    - [l_hand, r_upper_arm]
    - [l_hand, chest]
    - [l_hand, body]
    - [l_hand, l_thigh]

# What the controller reads instead of names. Each joint's role comes from its group here
# (heel: base, moved by walking only; torso: body, the virtual link; head: gaze; the rest: limb).
# The hands, in the controller's order (right, then left): each limb is derived from its tip's
# chain (the hand and the forearm, up to the elbow, the last avoidance joint).
end_effectors:
  - {name: right, tip: r_hand_tip}
  - {name: left, tip: l_hand_tip}
# The stereo midpoint and its optical axis in the head_tilt link (x forward).
camera: {point: camera, optical_axis: [1, 0, 0]}
# Contact goals rest on the segments of the upper-body link; U's x is forward.
torso: {forward: [1, 0, 0]}
