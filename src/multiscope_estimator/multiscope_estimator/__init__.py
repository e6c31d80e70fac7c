"""MultiSCOPE in-hand pose estimation. ``core`` is ROS-free; the rclpy node lives beside it."""

__all__: list[str] = []
