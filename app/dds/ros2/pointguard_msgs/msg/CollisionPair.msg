# Two robot segments and their distance (CollisionPair.idl).
string segment_a                   # the moving segment (carries p_1)
string segment_b
float64 distance                   # d [m]
