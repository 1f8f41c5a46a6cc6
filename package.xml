<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>aeq_ros</name>
  <version>0.1.0</version>
  <description>
    Path planning on grid maps by reinforcement learning: AEQ (adaptive-exploration Q-learning),
    classic Q-learning and SARSA, with a grid-map publisher, a learner that publishes its greedy
    path as nav_msgs/Path, and a success-rate monitor.
  </description>
  <maintainer email="aeq-ros@example.com">The aeq_ros Authors</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <!-- the planner (nav2's planner_server's stand-in): its action, its bond with nav2's
       lifecycle_manager, and the robot's pose from TF; in a venv of the PyPI wheels, make
       builds the first two (interfaces/) and the pose comes from a topic instead -->
  <exec_depend>nav2_msgs</exec_depend>
  <exec_depend>bond</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- the sweeps of experiment (scen files): Dask distributed and a progress bar -->
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>

  <test_depend>lifecycle_msgs</test_depend>
  <test_depend>action_msgs</test_depend>
  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>ament_xmllint</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <!-- test/system/test_bag_recorder.py also reads bags with the mcap package (pip install mcap): rosdep
       has no key for it -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
