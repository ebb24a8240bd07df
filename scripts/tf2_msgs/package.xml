<?xml version="1.0"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>Minimal tf2_msgs (TFMessage only), built by uvms_sim_ros's setup_env.sh where
    the ROS 2 package is not installed. Wire-compatible with the real tf2_msgs/msg/TFMessage.</description>
  <maintainer email="noreply@example.com">uvms_sim_ros contributors</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
