"""ROS-free numpy core of MultiSCOPE, in rooms by concept, each importing only the rooms before it.

``common`` (errors, compiled loops) < ``geometry`` (poses, objects, SDFs, grasps) < ``sensing`` (signals to pokes)
< ``polish`` (least-squares polish) < ``filter`` (CPFGrasp, SCOPE, MultiSCOPE) < ``policy`` (next poke, stopping);
``pipeline`` (signals -> estimates, the one code path of the node and of offline estimation) and ``spec`` (a run's
configuration) sit on top. ``tests/test_layers.py`` holds the order. Nothing here imports rclpy or message types.
"""

from multiscope_estimator.core.common.errors import EstimatorError, GraspError, ModelError

__all__ = ["EstimatorError", "GraspError", "ModelError"]
