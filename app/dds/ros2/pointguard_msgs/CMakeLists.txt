# A ROS 2 package (colcon build), not part of pointguard's own build: copy this folder into
# a ROS 2 workspace to echo and publish pointguard's own topics from ROS 2.
cmake_minimum_required(VERSION 3.8)
project(pointguard_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(std_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  msg/Target.msg msg/Targets.msg msg/CollisionPair.msg msg/CollisionStatus.msg msg/Command.msg
  DEPENDENCIES builtin_interfaces geometry_msgs std_msgs)
ament_package()
