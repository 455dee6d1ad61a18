# An operator's request to the controller (Command.idl).
uint8 ENABLE_OCCLUSION_AVOIDANCE=0
uint8 DISABLE_OCCLUSION_AVOIDANCE=1
uint8 ATTACH_OBJECT=2              # body schema: a capsule held by hand
uint8 DETACH_OBJECT=3
uint8 SET_AVOIDANCE_MODE=4         # uses avoidance_mode
uint8 SET_MANUAL_TARGET=5          # uses hand and target
uint8 CLEAR_MANUAL_TARGET=6        # uses hand
uint8 HAND_RIGHT=0
uint8 HAND_LEFT=1
uint8 MODE_CLOSEST_PAIR=0
uint8 MODE_ALL_YELLOW_PAIRS=1
uint8 MODE_TASK_QP=2
std_msgs/Header header
uint8 kind
uint8 hand
float64 object_radius              # [m] of the attached capsule
float64 object_length              # [m] along the hand axis
uint8 avoidance_mode
geometry_msgs/Point target         # p_BT [m] of the manual target, in B
