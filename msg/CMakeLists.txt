cmake_minimum_required(VERSION 3.8...3.31)
project(rotor_rig_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SampleBlock.msg"
  "msg/SpeedCommand.msg"
  "msg/SfdEnable.msg"
  "msg/DefectCommand.msg"
  "msg/RigState.msg"
  "msg/DefectTruth.msg"
  "msg/RigTruth.msg"
  "msg/FaultReport.msg"
  "msg/Score.msg"
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
