"""Errors raised by the estimator core."""


class EstimatorError(Exception):
    """Base class of every error raised by the estimator core."""


class ModelError(EstimatorError):
    """An object model could not be loaded or built (missing, empty or unusable mesh, unknown name)."""


class GraspError(EstimatorError):
    """No valid grasp could be found (prior sampling or noise model gave up after its capped tries)."""
