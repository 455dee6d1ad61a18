# One tracked target (app/dds/idl/pointguard_msgs/msg/Target.idl).
uint8 HAND_RIGHT=0
uint8 HAND_LEFT=1
uint32 id                          # AprilTag id
uint8 hand                         # HAND_*: the hand that points at it
geometry_msgs/Point position       # p_BT [m]: target T in the base frame B
geometry_msgs/Vector3 velocity     # v_BT [m/s]
bool visible                       # seen in the latest perception frame
float64 stale_age                  # [s] since the last observation
builtin_interfaces/Time stamp      # time of the last observation
