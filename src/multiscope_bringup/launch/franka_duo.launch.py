"""Start the MultiSCOPE estimator (optionally the calibration node and the MCAP recorder) beside franka_ros2.

Needs a full ROS 2 install with ``launch`` and ``launch_ros`` (the PyPI wheels of this workspace have neither; there,
start the executables directly as README.md shows). Usage::

    ros2 launch multiscope_bringup franka_duo.launch.py \
        params_file:=/path/to/my_cell.yaml record:=true bag:=/data/session_01 calibrate:=false

``params_file`` is the cell's one parameter file (``config/franka_duo.yaml`` is the template): its ``/**`` section
configures every node, its ``/multiscope_estimator`` and ``/multiscope_calibration`` sections each node.

Topics: the estimator subscribes to ``joint_state_topic`` and ``wrench_topic`` of ``params_file`` with ``{arm}``
replaced by ``tool_arm`` / ``probe_arm``. If your drivers publish elsewhere, either edit those templates or remap
here, e.g. ``tool_joint_states:=/robot1/joint_states`` (every remap argument below defaults to the template's value,
so leaving them alone changes nothing).
"""

from __future__ import annotations

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

WRENCH = "franka_robot_state_broadcaster/external_wrench_in_stiffness_frame"
JOINTS = "franka_robot_state_broadcaster/measured_joint_states"


def generate_launch_description() -> LaunchDescription:
    """The estimator node with one parameter file, optional remaps per arm, and the optional recorder."""
    share = Path(get_package_share_directory("multiscope_bringup"))
    cfg = LaunchConfiguration
    args = [
        DeclareLaunchArgument("params_file", default_value=str(share / "config" / "franka_duo.yaml")),
        DeclareLaunchArgument("tool_arm", default_value="left", description="namespace of the arm holding the tool"),
        DeclareLaunchArgument("probe_arm", default_value="right", description="namespace of the probe arm"),
        DeclareLaunchArgument("tool_joint_states", default_value=["/", cfg("tool_arm"), "/" + JOINTS]),
        DeclareLaunchArgument("tool_wrench", default_value=["/", cfg("tool_arm"), "/" + WRENCH]),
        DeclareLaunchArgument("probe_joint_states", default_value=["/", cfg("probe_arm"), "/" + JOINTS]),
        DeclareLaunchArgument("probe_wrench", default_value=["/", cfg("probe_arm"), "/" + WRENCH]),
        DeclareLaunchArgument("record", default_value="false", description="record every topic to MCAP"),
        DeclareLaunchArgument("calibrate", default_value="false", description="start the calibration node too"),
        DeclareLaunchArgument("bag", default_value="multiscope_session", description="new bag directory"),
    ]
    estimator = Node(
        package="multiscope_estimator",
        executable="estimator_node",
        name="multiscope_estimator",
        output="screen",
        parameters=[cfg("params_file"), {"tool_arm": cfg("tool_arm"), "probe_arm": cfg("probe_arm")}],
        remappings=[
            (["/", cfg("tool_arm"), "/" + JOINTS], cfg("tool_joint_states")),
            (["/", cfg("tool_arm"), "/" + WRENCH], cfg("tool_wrench")),
            (["/", cfg("probe_arm"), "/" + JOINTS], cfg("probe_joint_states")),
            (["/", cfg("probe_arm"), "/" + WRENCH], cfg("probe_wrench")),
        ],
    )
    recorder = Node(
        package="multiscope_bringup",
        executable="recorder_node",
        name="multiscope_recorder",
        output="screen",
        parameters=[{"output": cfg("bag")}],
        condition=IfCondition(cfg("record")),
    )
    calibration = Node(
        package="multiscope_calibration",
        executable="calibration_node",
        name="multiscope_calibration",
        output="screen",
        parameters=[cfg("params_file"), {"tool_arm": cfg("tool_arm"), "probe_arm": cfg("probe_arm")}],
        condition=IfCondition(cfg("calibrate")),
    )
    return LaunchDescription([*args, estimator, calibration, recorder])
