"""Bring-up of MultiSCOPE-ROS: parameter files and the ``multiscope`` command-line front end."""

__all__: list[str] = []
