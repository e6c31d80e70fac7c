"""The objects and their geometry: poses, shapes, meshes and SDFs, snapping, lines of action, grasps.

SE(3) and the in-hand SE(2) pose (``se3``), the built-in shapes, object models with their SDFs and surface samples,
surface snapping, a wrench's line of action (``lines``), the gripper model and grasp validity (``grasp``).

May import: ``common``.
"""
