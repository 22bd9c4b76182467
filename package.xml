<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>kite_sim_ros</name>
  <version>0.1.0</version>
  <description>
    Particle-system simulator of a tethered rigid-wing kite (Karadayi 2016, TU Delft) for
    airborne wind energy: aircraft, reeling tether, lookup aerodynamics and winch, stepped at 50 Hz.
  </description>
  <maintainer email="team@kite-sim-ros.invalid">kite_sim_ros team</maintainer>
  <license>MIT</license>

  <!-- ROS packages (rosdep keys of ros2/rosdistro) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <!-- Python libraries with rosdep keys (rosdistro rosdep/python.yaml) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- PIP ONLY: no rosdep key exists for these; after rosdep install, in the workspace's
       Python: pip install mcap assimulo-testing foxglove-sdk gymnasium
       dask distributed pyarrow
       (the versions of requirements/lock.txt; docs/design.md section 7) -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
