"""``calibration_node``: live EE-to-EE calibration of the probe arm's base, started and stopped by services.

``~/start`` (std_srvs/Trigger) clears the log and starts collecting both arms' joint states (best effort, KEEP_LAST
100, as the drivers publish them); guide the rigidly attached EEs through the workspace, turning them; ``~/stop``
pairs the samples by stamp, fits the full 6-DoF correction (``core.icp``), and publishes ``multiscope/calibration``
(``multiscope_msgs/CalibrationResult``), ``multiscope/calibration/probe_arm_base`` (``TransformStamped``,
``world_frame`` -> corrected base), both reliable and transient local, the corrected ``world_frame -> base_frame`` of
the probe arm on ``/tf_static``, and writes ``calibration.json``/``calibration.yaml`` into ``output_dir`` when set.
A degenerate session is answered with ``success: false`` and the one-line reason;
the node keeps running. Parameter names are the estimator's, so one parameter file configures both.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import try_shutdown
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from multiscope_calibration.core.icp import CalibrationConfig, CalibrationError, CalibrationFit, corrected_base
from multiscope_calibration.core.samples import JointSampleLog
from multiscope_calibration.core.session import attachment_matrix, calibrate, write_outputs
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from multiscope_estimator.node.boundary import InputRejectedError, joint_positions, stamp_ns, to_time
from multiscope_estimator.node.cell import declare_cell_parameters, read_cell
from multiscope_estimator.node.spin import init, spin_until_shutdown
from multiscope_estimator.node.tf import create_tf_publishers, tf_message, transform_msg
from multiscope_msgs.msg import CalibrationResult

INPUT_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
# the simulator's attachment (panda_sim_bridge.core.coupled.EE1_T_EE2): x, y, z (m), roll, pitch, yaw (rad)
DEFAULT_ATTACHMENT = [0.0, 0.0, 0.02, float(np.pi), 0.0, 0.0]


class CalibrationNode(Node):
    """See the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("multiscope_calibration", **kwargs)
        declare_cell_parameters(self)
        d = self.declare_parameter
        d("attachment", DEFAULT_ATTACHMENT)  # tool EE -> probe EE while attached: x, y, z, roll, pitch, yaw
        d("pairing_tolerance_s", 0.002)
        d("max_pairs", 400)
        d("min_samples", 20)
        d("output_dir", "")  # write calibration.json / calibration.yaml here on stop (must not exist)
        cell = read_cell(self)
        self.arms = cell.arms
        self.cell = cell
        self.kin = [ArmKinematics(u, f, b) for u, f, b in zip(cell.urdfs, cell.frames, cell.bases, strict=True)]
        self.names = [k.joint_names for k in self.kin]
        self.log = JointSampleLog()
        self.collecting = False
        self.rejected: dict[str, int] = {}
        self.pub_result = self.create_publisher(CalibrationResult, "multiscope/calibration", LATCHED_QOS)
        self.pub_base = self.create_publisher(TransformStamped, "multiscope/calibration/probe_arm_base", LATCHED_QOS)
        _, self.pub_tf_static = create_tf_publishers(self)
        for i, arm in enumerate(self.arms):
            topic = cell.joint_state_topic.format(arm=arm)
            self.create_subscription(JointState, topic, self._cb(i), INPUT_QOS)
        self.create_service(Trigger, "~/start", self._on_start)
        self.create_service(Trigger, "~/stop", self._on_stop)
        self.fit: CalibrationFit | None = None

    def _param(self, name: str) -> Any:
        return self.get_parameter(name).value

    def _cb(self, arm: int) -> Any:
        def cb(msg: JointState) -> None:
            if not self.collecting:
                return
            try:
                q = joint_positions(msg, self.names[arm])
            except InputRejectedError as rej:
                if rej.reason not in self.rejected:
                    self.get_logger().warning(f"rejecting {self.arms[arm]} joint state: {rej} (further only counted)")
                self.rejected[rej.reason] = self.rejected.get(rej.reason, 0) + 1
                return
            self.log.add(arm, stamp_ns(msg), q)

        return cb

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.log.clear()
        self.rejected.clear()
        self.collecting = True
        response.success, response.message = True, "collecting joint states of " + " and ".join(self.arms)
        return response

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.collecting = False
        try:
            fit = self.compute()
        except (CalibrationError, ValueError, OSError) as err:
            self.get_logger().error(f"calibration failed: {err}")
            response.success, response.message = False, str(err)
            return response
        response.success = True
        response.message = f"{fit.samples} pairs, RMS {fit.rms_before_m * 1e3:.2f} mm -> {fit.rms_after_m * 1e3:.2f} mm"
        self.get_logger().info(f"calibration: {response.message}")
        return response

    def compute(self) -> CalibrationFit:
        """Pair, fit, publish and (optionally) write the result of the collected session."""
        tol = int(float(self._param("pairing_tolerance_s")) * 1e9)
        stamps, q1, q2 = self.log.pairs(tol, int(self._param("max_pairs")))
        if len(stamps) == 0:
            raise CalibrationError(f"no joint-state pairs within {tol * 1e-6:.1f} ms (samples {self.log.counts()})")
        cfg = CalibrationConfig(min_samples=int(self._param("min_samples")))
        attachment = attachment_matrix(list(self._param("attachment")))
        fit = calibrate(self.kin[0], self.kin[1], q1, q2, attachment, cfg)
        nominal = self.kin[1].world_T_base
        stamp = to_time(int(stamps[-1]))
        world = self.cell.world_frame
        result = CalibrationResult()
        result.header.stamp, result.header.frame_id, result.arm = stamp, world, self.arms[1]
        result.base_correction = transform_msg(fit.correction, stamp, world, world).transform
        result.rms_before_m, result.rms_after_m, result.sample_count = fit.rms_before_m, fit.rms_after_m, fit.samples
        self.pub_result.publish(result)
        base = corrected_base(nominal, fit)
        corrected = transform_msg(base, stamp, world, self.cell.base_frames[1])
        self.pub_base.publish(corrected)
        self.pub_tf_static.publish(tf_message([corrected]))
        out = str(self._param("output_dir"))
        if out:
            extra = {"source": "calibration_node", "rejected": {**self.rejected, **self.log.rejected}}
            write_outputs(Path(out), fit, nominal, self.arms[1], extra)
        self.fit = fit
        return fit


def main(args: list[str] | None = None) -> None:
    """Entry point of ``ros2 run multiscope_calibration calibration_node``; one-line error on bad parameters."""
    init(args=args)
    try:
        node = CalibrationNode()
    except (OSError, ValueError) as err:  # a missing URDF, no robot description, a malformed base
        print(f"calibration_node: error: {err}")
        try_shutdown()
        raise SystemExit(1) from None
    try:
        spin_until_shutdown(node)
    finally:
        node.destroy_node()
        try_shutdown()


if __name__ == "__main__":
    main()
