# control_msgs/FollowJointTrajectory (and the two tolerance messages it needs), the action a ros2_control
# JointTrajectoryController serves (franka_ros2's fr3_arm_controller, MoveIt's interface), for environments without
# control_msgs (the PyPI ros-jazzy wheels). Same package name, type names and definitions as ros-controls/control_msgs
# 5.8.0 (jazzy), so the type hashes and the wire format are the standard ones. Where another prefix already provides
# control_msgs (a franka_ros2 workspace, a system ROS install) this package builds and installs nothing, so the real
# one is never shadowed, whether or not scripts/bootstrap.sh skipped it.
cmake_minimum_required(VERSION 3.16)
project(control_msgs)

include("${CMAKE_CURRENT_SOURCE_DIR}/../cmake/skip_if_provided.cmake")
if(MULTISCOPE_PROVIDED_ELSEWHERE)
  return()
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(action_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/JointTolerance.msg"
  "msg/JointComponentTolerance.msg"
  "action/FollowJointTrajectory.action"
  DEPENDENCIES action_msgs builtin_interfaces std_msgs trajectory_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
