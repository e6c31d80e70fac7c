# Parameters of the simulated cell (sim_node's defaults), in the layout of franka_duo.yaml: the cell's section
# (/**) and each node's own. Load with: estimator_node --ros-args --params-file estimator.yaml
/**:
  ros__parameters:
    tool_arm: panda_1                      # arm holding the tool (topic and frame prefix)
    probe_arm: panda_2                     # arm holding the probe
    joint_state_topic: "{arm}/joint_states"   # relative: resolved under the node's namespace
    wrench_topic: "{arm}/franka_robot_state_broadcaster/external_wrench_in_stiffness_frame"
    ee_frame: "{arm}_grasptarget"          # EE (stiffness) frame of each arm; the wrenches must be in it
    base_frame: "{arm}_link0"
    world_frame: world
    tool_arm_urdf: ""                      # URDF file; empty: the arm's latched robot_description topic
    probe_arm_urdf: ""
    robot_description_topic: "{arm}/robot_description"
    tool_arm_base: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]   # x, y, z (m), roll, pitch, yaw (rad) in world_frame
    probe_arm_base: [1.0, 0.0, 0.0, 0.0, 0.0, 3.141592653589793]

/**/multiscope_estimator:  # any namespace (-r __ns:=/cell_a): ROS 2 matches the wildcard
  ros__parameters:
    tool: wrench                           # built-in name (wrench, hex_key, pawl, gear) or a mesh path
    probe: probe
    tool_frame: multiscope_tool            # TF child of the tool arm's EE frame
    probe_frame: multiscope_probe
    autostart: true
    seed: 0
    n_opp: 40                              # object pose particles per object
    n_scope_steps: 20                      # SCOPE steps per poke
    n_clp_min: 20                          # contact location particles per OPP (at least)
    max_pairs_per_opp: 2                   # selected pairs sharing one OPP, at most (0: no cap, ~12 % faster)
    refine_estimate: true                  # least-squares polish of each estimate on the recent pokes
    mu: 0.4                                # friction coefficient of the cone
    pairing_tolerance_s: 0.005             # joint state / wrench pairing by stamp
    onset_force: 0.6                       # N, zeroed force that starts a poke
    release_force: 0.3                     # N, below which it ends
    max_force: 200.0                       # N, wrenches above are rejected as spikes
    input_drain_period_s: 0.01             # s, inputs taken from their queues in batches this often
    input_queue_depth: 1000                # messages per input queue (>= rate x the longest pause)
    update_in_process: true                # MultiSCOPE updates in a worker process (no GIL contention at 1 kHz)
