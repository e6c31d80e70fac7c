"""The poke executor's ROS-free core: a recommended poke (``multiscope/next_poke``) turned into arm motion.

``config`` (its safety limits and motion settings), ``ik`` (Pinocchio inverse kinematics on the arm-only model),
``plan`` (the approach planned from the estimates alone: where the estimated probe meets the estimated tool, a
standoff, a guarded straight line, checks), ``guard`` (the guarded move's state machine over the wrist force).
The node (``multiscope_bringup.ros.poke_executor_node``) and the in-process simulated cell run this same code.
It never reads the truth; it imports only the estimator's core.
"""
