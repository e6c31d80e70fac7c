<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>multiscope_estimator</name>
  <version>0.1.0</version>
  <description>MultiSCOPE in-hand pose estimation of two grasped objects from joint states and wrist wrenches: a ROS-free numpy core (tool segmentation, CPFGrasp, SCOPE, MultiSCOPE) and a thin rclpy node.</description>
  <maintainer email="maintainers@multiscope-ros.org">MultiSCOPE-ROS maintainers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-trimesh</exec_depend>
  <exec_depend>python3-sklearn</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>multiscope_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-libigl</exec_depend>
  <exec_depend>python3-shapely</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>python3-rosbags</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
