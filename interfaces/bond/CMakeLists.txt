# bond's Constants and Status messages, as bond_core defines them (the same type hashes as
# bond's; bondpy imports Constants).
cmake_minimum_required(VERSION 3.21)
project(bond)

find_package(ament_cmake REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../wheel_targets.cmake)
aeq_find_python_generators()
aeq_drop_missing_include_dirs()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Constants.msg"
  "msg/Status.msg"
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
