# Every tracked target of one perception frame (Targets.idl).
std_msgs/Header header             # stamp: perception frame time; frame_id: base
Target[<=16] targets
