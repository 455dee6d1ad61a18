<?xml version="1.0"?>
<package format="3">
  <name>pointguard_msgs</name>
  <version>0.1.0</version>
  <description>pointguard's own message types, for ROS 2 nodes that talk to pointguard over DDS.
    Field for field the ROS form of app/dds/idl/pointguard_msgs/msg/*.idl.</description>
  <maintainer email="pointguard@example.org">pointguard</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
