# tf2_msgs/TFMessage, the one type of ros2/geometry2's tf2_msgs that /tf and /tf_static carry, for environments
# without tf2_msgs (the PyPI ros-jazzy wheels). Same package name, type name and definition as upstream, so the
# type hash and the wire format are the standard ones. Where another prefix already provides tf2_msgs (a system ROS
# install, a franka_ros2 workspace) this package builds and installs nothing, so the real one is never shadowed,
# whether or not scripts/bootstrap.sh skipped it.
cmake_minimum_required(VERSION 3.16)
project(tf2_msgs)

include("${CMAKE_CURRENT_SOURCE_DIR}/../cmake/skip_if_provided.cmake")
if(MULTISCOPE_PROVIDED_ELSEWHERE)
  return()
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
