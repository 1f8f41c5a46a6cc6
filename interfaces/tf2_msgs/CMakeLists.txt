# tf2_msgs with only TFMessage, geometry2's Jazzy definition (the same type hash as tf2's): the
# message of /tf and /tf_static.
cmake_minimum_required(VERSION 3.21)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../wheel_targets.cmake)
aeq_find_python_generators()
aeq_drop_missing_include_dirs()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
