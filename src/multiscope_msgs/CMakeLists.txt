cmake_minimum_required(VERSION 3.16)
project(multiscope_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Particle.msg"
  "msg/ParticleCloud.msg"
  "msg/ContactParticles.msg"
  "msg/PokeEvent.msg"
  "msg/EstimatorStatus.msg"
  "msg/CalibrationResult.msg"
  "msg/NextPoke.msg"
  "srv/Poke.srv"
  DEPENDENCIES builtin_interfaces geometry_msgs std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
