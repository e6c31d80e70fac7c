# For this workspace's fallback interface packages (src/tf2_msgs, src/control_msgs): sets MULTISCOPE_PROVIDED_ELSEWHERE
# when a prefix other than this workspace's install space already has a package of the same name, so that the
# fallback builds nothing and never shadows the real package (a franka_ros2 workspace, a system ROS install).
# Looks in AMENT_PREFIX_PATH and CMAKE_PREFIX_PATH, as ament's own package lookup does.
set(MULTISCOPE_PROVIDED_ELSEWHERE FALSE)
# this workspace's install space: the parent of an isolated install prefix (<install>/<package>), else the prefix
get_filename_component(_multiscope_leaf "${CMAKE_INSTALL_PREFIX}" NAME)
set(_multiscope_install_root "${CMAKE_INSTALL_PREFIX}")
if(_multiscope_leaf STREQUAL PROJECT_NAME)
  get_filename_component(_multiscope_install_root "${CMAKE_INSTALL_PREFIX}" DIRECTORY)
endif()
string(REPLACE ":" ";" _multiscope_prefixes "$ENV{AMENT_PREFIX_PATH}:$ENV{CMAKE_PREFIX_PATH}")
foreach(_prefix IN LISTS _multiscope_prefixes)
  if(_prefix STREQUAL "")
    continue()
  endif()
  string(FIND "${_prefix}/" "${_multiscope_install_root}/" _at)
  if(_at EQUAL 0)
    continue()  # this workspace's own install space (merged or isolated)
  endif()
  if(EXISTS "${_prefix}/share/${PROJECT_NAME}/package.xml")
    message(STATUS "${PROJECT_NAME} is provided by ${_prefix}: this workspace's fallback builds nothing")
    set(MULTISCOPE_PROVIDED_ELSEWHERE TRUE)
    break()
  endif()
endforeach()
