"""rclpy nodes of the bringup package (recorder)."""
