"""ROS-free simulation core of panda_sim_bridge: two Pandas in pybullet, pokes, and sensor readouts."""
