"""Two simulated Franka Pandas in pybullet that publish like the Franka drivers (see the package README)."""
