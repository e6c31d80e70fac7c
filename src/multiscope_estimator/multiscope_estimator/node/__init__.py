"""The rclpy layer of the estimator: message conversion at the boundary and the lifecycle node."""
