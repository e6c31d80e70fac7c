"""ROS-free numpy core of MultiSCOPE: object models, segmentation, CPFGrasp, SCOPE and MultiSCOPE.

Nothing under this package imports rclpy or message types.
"""

from multiscope_estimator.core.errors import EstimatorError, GraspError, ModelError

__all__ = ["EstimatorError", "GraspError", "ModelError"]
