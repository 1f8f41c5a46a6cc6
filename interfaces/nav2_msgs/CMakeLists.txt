# nav2_msgs with only what the planner serves and its costmap publishes, Jazzy's definitions
# (the same type hashes as nav2's).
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
  "msg/CostmapMetaData.msg"
  "msg/Costmap.msg"
  "srv/ClearCostmapAroundRobot.srv"
  "srv/ClearCostmapExceptRegion.srv"
  "srv/ClearEntireCostmap.srv"
  "srv/GetCostmap.srv"
  "srv/IsPathValid.srv"
  "action/ComputePathThroughPoses.action"
  "action/ComputePathToPose.action"
  DEPENDENCIES builtin_interfaces geometry_msgs nav_msgs std_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
