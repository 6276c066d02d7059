cmake_minimum_required(VERSION 3.16)
project(cyborg_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SwarmState.msg"
  "msg/PlanRound.msg"
  "msg/Stimulus.msg"
  "msg/RefusedStimulus.msg"
  "msg/StimulusRound.msg"
  "msg/BackpackStatus.msg"
  "msg/ArenaEvent.msg"
  "msg/MocapFrame.msg"
  "msg/SwarmMetrics.msg"
  "msg/UwbRanges.msg"
  "msg/StepSpeeds.msg"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
