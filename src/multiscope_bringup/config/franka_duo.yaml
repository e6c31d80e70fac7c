# One parameter file for a bimanual Franka cell beside franka_ros2: every MultiSCOPE node reads the cell's section
# (/**: the estimator, the calibration node) and its own section below it. Units are SI, angles radians.
# Start the nodes with:  --ros-args --params-file franka_duo.yaml   (README.md, "On a real cell").
/**:
  ros__parameters:
    tool_arm: left                   # the driver namespace (and arm_prefix) of the arm holding the tool
    probe_arm: right                 # ... of the arm holding the probe
    # franka_ros2's state broadcaster topics ({arm} is replaced by each arm's name). measured_joint_states has the
    # 7 arm joints only: the estimator's kinematics use the joints before the EE frame, so that is complete.
    joint_state_topic: "/{arm}/franka_robot_state_broadcaster/measured_joint_states"
    wrench_topic: "/{arm}/franka_robot_state_broadcaster/external_wrench_in_stiffness_frame"
    # frames of franka_description with arm_prefix = the arm's name. FR3 as here; a Panda:
    # ee_frame "{arm}_panda_hand_tcp", base_frame "{arm}_panda_link0". The wrench must be in ee_frame (set the
    # stiffness frame to the hand TCP, franka_ros2's default).
    ee_frame: "{arm}_fr3_hand_tcp"
    base_frame: "{arm}_fr3_link0"
    world_frame: world
    # the arms' URDFs: files, or (empty) robot_state_publisher's latched robot_description of each arm
    tool_arm_urdf: ""
    probe_arm_urdf: ""
    robot_description_topic: "/{arm}/robot_description"
    robot_description_timeout_s: 30.0
    # world_frame -> base_frame of each arm: x, y, z (m), roll, pitch, yaw (rad, fixed axes). Measure the probe
    # arm's roughly, then calibrate it (calibration_node writes a file with the corrected value).
    tool_arm_base: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    probe_arm_base: [1.0, 0.0, 0.0, 0.0, 0.0, 3.141592653589793]

/**/multiscope_estimator:  # any namespace (-r __ns:=/cell_a): ROS 2 matches the wildcard
  ros__parameters:
    tool: wrench                     # built-in name (wrench, hex_key, pawl, gear) or a mesh file (metres)
    probe: probe
    tool_frame: multiscope_tool      # TF: <ee_frame of the tool arm> -> tool_frame is the tool's estimated pose
    probe_frame: multiscope_probe
    autostart: true                  # false: a lifecycle manager configures and activates it
    recommend_every_side: false      # true: multiscope/next_poke may name the tool's far side (your cell turns it)
    next_poke_objective: design      # the ranking: design (what earlier pokes saw least), pose or information

/**/multiscope_calibration:
  ros__parameters:
    attachment: [0.0, 0.0, 0.02, 3.141592653589793, 0.0, 0.0]  # tool EE -> probe EE while coupled (m, rad)
    output_dir: ""                   # write calibration.json / calibration.yaml here on ~/stop
