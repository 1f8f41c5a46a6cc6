# nav2_msgs with only ComputePathToPose, Jazzy's definition (the same type hash as nav2's).
cmake_minimum_required(VERSION 3.21)
project(nav2_msgs)

find_package(ament_cmake REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(nav_msgs REQUIRED)
find_package(std_msgs REQUIRED)
find_package(action_msgs REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../wheel_targets.cmake)
aeq_find_python_generators()
aeq_drop_missing_include_dirs()

rosidl_generate_interfaces(${PROJECT_NAME}
  "action/ComputePathToPose.action"
  DEPENDENCIES builtin_interfaces geometry_msgs nav_msgs std_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
