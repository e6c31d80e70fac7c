# tf2_msgs/TFMessage, the one type of ros2/geometry2's tf2_msgs that /tf and /tf_static carry, for environments
# without tf2_msgs (the PyPI ros-jazzy wheels). Same package name, type name and definition as upstream, so the
# type hash and the wire format are the standard ones. scripts/bootstrap.sh skips this package where the
# environment already has tf2_msgs, so that a system ROS install is never shadowed.
cmake_minimum_required(VERSION 3.16)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
