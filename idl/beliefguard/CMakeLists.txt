# The beliefguard ROS 2 interface package (built by colcon in a ROS 2 workspace, not by the project's
# own build): the .msg files only; the .idl beside them are what fastddsgen and idlc read.
cmake_minimum_required(VERSION 3.8)
project(beliefguard)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Sensing.msg"
  "msg/Observation.msg"
  "msg/Belief.msg"
  "msg/Proposal.msg"
  "msg/Command.msg"
  "msg/Actuation.msg"
  "msg/Clock.msg"
  "msg/Heartbeat.msg"
  DEPENDENCIES builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
