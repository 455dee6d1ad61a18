# The self-collision state of one control tick (CollisionStatus.idl).
uint8 ZONE_GREEN=0                 # d > d_a: whole-body motion only
uint8 ZONE_YELLOW=1                # d_b < d <= d_a: blended
uint8 ZONE_ORANGE=2                # d <= d_b: collision avoidance only
std_msgs/Header header
CollisionPair closest
float64 blending                   # f(d) in [0, 1]
float64 virtual_force              # F = k (d_a - d) when d < d_a, else 0
uint8 zone                         # ZONE_*
geometry_msgs/Point witness_a      # p_1 [m] on segment_a, in B
geometry_msgs/Point witness_b      # p_2 [m] on segment_b, in B
CollisionPair[<=64] yellow_pairs   # every pair with d <= d_a
