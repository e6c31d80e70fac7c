"""End-effector-to-end-effector ICP calibration of the second arm's base pose."""
