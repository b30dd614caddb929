<?xml version="1.0"?>
<!-- The beliefguard ROS 2 interface package: the .msg twins of the IDL in msg/, so ROS 2 nodes can echo and
     publish the rt/beliefguard/* topics (their types become beliefguard::msg::dds_::<Name>_ on the wire). -->
<package format="3">
  <name>beliefguard</name>
  <version>0.1.0</version>
  <description>Messages of the beliefguard distributed belief and safety service</description>
  <maintainer email="beliefguard@example.org">beliefguard</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
