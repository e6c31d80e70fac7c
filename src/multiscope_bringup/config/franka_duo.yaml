# Beside real franka_ros2 drivers: one namespace per arm (ROBOT1/ROBOT2 style), the state broadcaster's
# convenience topics, and franka_description's frames. Adjust the base poses to your table (or calibrate).
/multiscope_estimator:
  ros__parameters:
    tool_arm: left
    probe_arm: right
    joint_state_topic: "/{arm}/franka_robot_state_broadcaster/measured_joint_states"
    wrench_topic: "/{arm}/franka_robot_state_broadcaster/external_wrench_in_stiffness_frame"
    ee_frame: "{arm}_fr3_hand_tcp"
    tool_arm_urdf: "/path/to/left_fr3.urdf"
    probe_arm_urdf: "/path/to/right_fr3.urdf"
    tool_arm_base: [0.0, 0.0, 0.0, 0.0]
    probe_arm_base: [1.0, 0.0, 0.0, 3.141592653589793]
    tool: wrench
    probe: probe
