<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bond</name>
  <version>4.0.0</version>
  <description>
    bond's Constants and Status messages, as bond_core defines them, for aeq_ros's planner's
    heartbeat (bondpy imports Constants),
    built into a venv of ROS 2 Jazzy's PyPI wheels. A real Jazzy install uses bond's own.
  </description>
  <maintainer email="aeq-ros@example.com">The aeq_ros Authors</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
