"""ROS-free calibration maths: EE-to-EE ICP alignment of two arms' base poses."""
