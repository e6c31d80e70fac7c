<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>panda_sim_bridge</name>
  <version>0.1.0</version>
  <description>Two simulated Franka Pandas in pybullet that publish joint states and external wrenches like the Franka drivers, and poke on command.</description>
  <maintainer email="maintainers@multiscope-ros.org">MultiSCOPE-ROS maintainers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>multiscope_estimator</exec_depend>
  <exec_depend>multiscope_msgs</exec_depend>
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-pybullet</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-trimesh</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
