"""Benchmarks of the estimator core (ROS-free); run through `./multiscope benchmark`."""
