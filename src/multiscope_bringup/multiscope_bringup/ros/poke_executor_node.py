"""``poke_executor``: turns the estimator's recommended pokes into arm motion through the trajectory controllers.

Reads the run's ``EstimatorSpec`` (``/multiscope/config``: arms, EE frames, URDFs, the calibrated bases, input
topics, the objects), the estimates (``/multiscope/{tool,probe}/pose``; the nominal grasp before the first), each
arm's joint states and the probe arm's wrench (the spec's topics), and ``/multiscope/next_poke``. Each poke is
planned by the ROS-free core (``executor.plan``: IK on the arm-only model, joint limits, the workspace box, the
estimated tool's clearance; a line it cannot plan is refused with the reason and the next recommendation taken) and
executed as ``executor.motions`` describes, through each arm's ``FollowJointTrajectory`` action
(``action_template``; franka_ros2's ``/<arm>/fr3_arm_controller/follow_joint_trajectory``): a guarded move is
cancelled when the wrist force changes by ``force_threshold_n`` from its still window; a line that ends without
contact is a miss (reported on ``~/events``) and the next recommendation is taken; a force change past
``force_limit_n`` aborts the poke. Waits are in ROS time (``use_sim_time`` with a simulator) and bounded: nothing hangs.

Operation: ``pokes`` (parameter) pokes at start, 0 (default) to wait for ``~/arm`` (multiscope_msgs/srv/Poke:
``count`` pokes, 0 until the estimator's ``stop``); ``~/abort`` (std_srvs/Trigger) cancels the running goal and
retracts. ``dry_run``: plan and publish (``~/planned_trajectory`` JointTrajectory, ``~/planned_line`` Marker in
``world``), send nothing. ``~/events`` (std_msgs/String, JSON per poke): contact, miss, refused, aborted, failed.
Settings: ``executor_io.RANGES`` (units, ranges).
"""

from __future__ import annotations

import json
import threading
import time
from collections import deque
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import PoseWithCovarianceStamped, WrenchStamped
from rclpy.action.client import ActionClient
from rclpy.exceptions import ParameterException
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import ok, try_shutdown
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker

from control_msgs.action import FollowJointTrajectory
from multiscope_bringup.executor.motions import Motion, along_line, force_change, free_move, line_position
from multiscope_bringup.executor.plan import CellView, PlanError, PokePlan, plan_poke
from multiscope_bringup.ros import executor_io
from multiscope_bringup.ros.executor_io import PokeError, line_marker, se2_of, trajectory_msg, wait_future
from multiscope_estimator.core.geometry.objects import load_object
from multiscope_estimator.core.policy.ranked import with_shifted_lines
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from multiscope_estimator.core.spec import EstimatorSpec
from multiscope_estimator.node.boundary import stamp_ns
from multiscope_msgs.msg import NextPoke
from multiscope_msgs.srv import Poke
from panda_sim_bridge.core.actions import LINE_SWEEP_FIRST, LINE_SWEEP_M

SENSOR_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
MAX_MISSES = 6  # lines tried per poke after a miss before the poke is given up


class PokeExecutorNode(Node):
    """Thin rclpy layer over ``executor.plan`` and ``executor.motions`` (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("poke_executor", **kwargs)
        p = self.declare_parameter
        self.config = executor_io.declare_config(self)  # a value out of its range or inconsistent: one-line error
        self.dry_run = bool(p("dry_run", False).value)
        self.template = str(p("action_template", "/{arm}/fr3_arm_controller/follow_joint_trajectory").value)
        self.lock = threading.Lock()
        self.spec: EstimatorSpec | None = None
        self.kin: list[ArmKinematics] = []
        self.joints: list[np.ndarray | None] = [None, None]
        self.forces: deque[tuple[int, np.ndarray]] = deque(maxlen=5000)
        self.estimates = [np.zeros(3), np.zeros(3)]
        self.recommendation: Any = None
        self.used_stamp: int | None = None
        self.budget = int(p("pokes", 0).value)  # pokes still to make; < 0: until the estimator says stop
        self.shutdown_when_done = bool(p("shutdown_when_done", False).value)
        # s (wall): a poke the estimator does not answer with a new recommendation within this ends the run
        self.recommendation_timeout = float(p("recommendation_timeout_s", 60.0).value)
        self.failure = ""  # why the run ended early ('' while it has not): the process then exits with 1
        self._awaiting: float | None = None  # when the last poke ended (monotonic s), while no answer has come
        self.abort = threading.Event()
        self.home: np.ndarray | None = None
        self.fjt_clients: list[ActionClient] = []
        self.pub_events = self.create_publisher(String, "~/events", 10)
        self.pub_traj = self.create_publisher(JointTrajectory, "~/planned_trajectory", LATCHED_QOS)
        self.pub_marker = self.create_publisher(Marker, "~/planned_line", LATCHED_QOS)
        self.create_subscription(String, "/multiscope/config", self._on_spec, LATCHED_QOS)
        self.create_subscription(NextPoke, "/multiscope/next_poke", self._on_next, LATCHED_QOS)
        for i, obj in enumerate(("tool", "probe")):
            self.create_subscription(PoseWithCovarianceStamped, f"/multiscope/{obj}/pose",
                                     self._estimate_callback(i), LATCHED_QOS)  # fmt: skip
        self.create_service(Poke, "~/arm", self._on_arm)
        self.create_service(Trigger, "~/abort", self._on_abort)
        self.done = threading.Event()
        self._stop = threading.Event()
        self._worker = threading.Thread(target=self._run, daemon=True)
        self._worker.start()

    # ------------------------------------------------------------------ inputs
    def _on_spec(self, msg: String) -> None:
        if self.spec is not None:
            return
        try:
            spec = EstimatorSpec.from_json(msg.data)
            kin = [ArmKinematics(u, f, np.array(b).reshape(4, 4)) for u, f, b in
                   zip(spec.urdfs, spec.frames, spec.bases, strict=True)]  # fmt: skip
        except (ValueError, KeyError, TypeError, RuntimeError) as err:
            self.get_logger().error(f"unusable /multiscope/config: {err}")
            return
        self.kin = kin
        self.models = (load_object(spec.tool), load_object(spec.probe))
        for i, topic in enumerate(spec.joint_state_topics or [f"/{a}/joint_states" for a in spec.arms]):
            self.create_subscription(JointState, topic, self._joints_callback(i), SENSOR_QOS)
        self.create_subscription(WrenchStamped, spec.wrench_topics[1], self._on_wrench, SENSOR_QOS)
        self.fjt_clients = [ActionClient(self, FollowJointTrajectory, self.template.format(arm=a)) for a in spec.arms]
        self.spec = spec

    def _joints_callback(self, i: int) -> Any:
        return lambda msg: self._on_joints(i, msg)

    def _estimate_callback(self, i: int) -> Any:
        return lambda msg: self._on_estimate(i, msg)

    def _on_joints(self, i: int, msg: JointState) -> None:
        names = self.kin[i].joint_names
        try:
            q = np.array([msg.position[list(msg.name).index(n)] for n in names], dtype=np.float64)
        except (ValueError, IndexError):
            return  # not this arm's joints: ignored (the estimator counts such rejections)
        with self.lock:
            self.joints[i] = q
            if i == 1 and self.home is None:
                self.home = q.copy()

    def _on_wrench(self, msg: WrenchStamped) -> None:
        f = msg.wrench.force
        with self.lock:
            self.forces.append((stamp_ns(msg), np.array([f.x, f.y, f.z])))

    def _on_estimate(self, i: int, msg: PoseWithCovarianceStamped) -> None:
        with self.lock:
            self.estimates[i] = se2_of(msg)

    def _on_next(self, msg: NextPoke) -> None:
        with self.lock:
            self.recommendation = msg

    def _on_arm(self, request: Poke.Request, response: Poke.Response) -> Poke.Response:
        with self.lock:
            self.budget = int(request.count) if request.count > 0 else -1
        response.success, response.message = True, f"armed for {request.count or 'until stop'} poke(s)"
        return response

    def _on_abort(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.abort.set()
        with self.lock:
            self.budget = 0
        response.success, response.message = True, "aborting: the running goal is cancelled and the probe retracts"
        return response

    # ------------------------------------------------------------------ the worker
    def _now_ns(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _sleep(self, seconds: float) -> None:
        end = self._now_ns() + int(seconds * 1e9)
        wall_end = time.monotonic() + 10.0 * seconds + 5.0  # a clock that stopped (the simulator died)
        while self._now_ns() < end and not self._stop.is_set():
            if time.monotonic() > wall_end:
                raise PokeError("ROS time stopped: is the simulator (or /clock) still running?")
            time.sleep(0.002)

    def _event(self, **fields: Any) -> None:
        self.pub_events.publish(String(data=json.dumps(fields)))
        self.get_logger().info(json.dumps(fields))

    def _run(self) -> None:
        while not self._stop.is_set():
            with self.lock:
                rec, ready = self.recommendation, self.spec is not None and all(q is not None for q in self.joints)
                due = rec is not None and ready and (self.budget != 0 or self.dry_run)
                fresh = rec is not None and stamp_ns(rec) != self.used_stamp
            if not (due and fresh):
                if self._awaiting is not None and time.monotonic() - self._awaiting > self.recommendation_timeout:
                    self._fail(
                        f"no new recommendation {self.recommendation_timeout:g} s after the last poke: the "
                        "estimator did not detect it (is the force threshold reached? see its /diagnostics)"
                    )
                time.sleep(0.01)
                continue
            self._awaiting = None
            self.used_stamp = stamp_ns(rec)
            if rec.stop and self.budget < 0:
                self._event(result="stopped", reason=rec.stop_reason)
                with self.lock:
                    self.budget = 0
                self.done.set()
                continue
            self.abort.clear()
            try:
                outcome = self._poke(rec)
            except PokeError as err:
                self._event(result="aborted", reason=str(err))
                self._retract_home()
                outcome = "aborted"
            if outcome == "contact":
                self._awaiting = time.monotonic()
            with self.lock:
                if outcome == "contact" and self.budget > 0:
                    self.budget -= 1
                if outcome != "contact" and not self.dry_run:
                    self.failure = f"poke not made: {outcome}"
                    self.budget = 0  # a poke that could not be made stops the run: the operator re-arms
                if self.budget == 0 or (self.dry_run and outcome == "planned"):
                    self.done.set()  # a dry run plans the recommendation it has, and nothing moves to change it

    def _fail(self, reason: str) -> None:
        """End the run with ``reason`` (logged, on ``~/events``; the process exits with 1)."""
        self._event(result="failed", reason=reason)
        self.get_logger().error(reason)
        with self.lock:
            self.failure, self.budget, self._awaiting = reason, 0, None
        self.done.set()

    def _view(self) -> CellView:
        with self.lock:
            q_tool, q_probe = (np.asarray(q).copy() for q in self.joints)
            home = self.home if self.home is not None else q_probe
            tool_pose, probe_pose = (e.copy() for e in self.estimates)
        return CellView(self.kin[0], self.kin[1], self.models[0], self.models[1], tool_pose, probe_pose,
                        q_tool, q_probe, home)  # fmt: skip

    def _poke(self, rec: Any) -> str:
        points = np.array([[p.x, p.y, p.z] for p in rec.ranked_points]).reshape(-1, 3)
        approaches = np.array([[a.x, a.y, a.z] for a in rec.ranked_approaches]).reshape(-1, 3)
        lead = np.array([rec.probe_lead.x, rec.probe_lead.y, rec.probe_lead.z])
        lead_ee = lead / np.linalg.norm(lead) if np.linalg.norm(lead) > 0.5 else None
        # a line that missed is retried beside itself before the next one, as the in-process executor does
        points, approaches, _ = with_shifted_lines(points, approaches, LINE_SWEEP_M, LINE_SWEEP_FIRST)
        first = 0
        for _ in range(MAX_MISSES + 1):
            view = self._view()
            try:
                plan = plan_poke(points, approaches, lead_ee, view, self.config, first)
            except PlanError as err:
                self._event(result="refused", reason=str(err)[:400])
                return "refused"
            self._publish_plan(plan)
            if self.dry_run:
                self._event(result="planned", rank=plan.rank, turned=plan.turned, dry_run=True)
                return "planned"
            outcome = self._execute(plan, view)
            self._event(result=outcome, rank=plan.rank, turned=plan.turned)
            if outcome == "contact":
                return outcome
            first = plan.rank + 1
        return "miss"

    def _execute(self, plan: PokePlan, view: CellView) -> str:
        cfg = self.config
        if float(np.max(np.abs(plan.q_tool - view.q_tool))) > 1e-3:
            self._move(0, free_move(view.q_tool, plan.q_tool, cfg))
        self._move(1, free_move(view.q_probe, plan.line_q[0], cfg))
        start_ee = self.kin[1].fk(plan.line_q[0])[:3, 3]
        self._sleep(cfg.settle_s)
        end = float(plan.line_s[-1])
        if not self._move(1, along_line(plan, 0.0, end, cfg.approach_speed_m_s), guarded=True):
            self._retract(plan, start_ee)
            return "miss"
        touched = line_position(plan, self.kin[1].fk(self._joints(1)), start_ee)
        self._move(1, along_line(plan, touched, touched - cfg.backoff_m, cfg.approach_speed_m_s))
        self._sleep(cfg.settle_s)
        slow = along_line(plan, touched - cfg.backoff_m, touched + cfg.slow_travel_m, cfg.slow_speed_m_s)
        contact = self._move(1, slow, guarded=True)
        if contact:
            self._sleep(cfg.hold_s)
        self._retract(plan, start_ee)
        return "contact" if contact else "miss"

    def _retract(self, plan: PokePlan, start_ee: np.ndarray) -> None:
        here = line_position(plan, self.kin[1].fk(self._joints(1)), start_ee)
        self._move(1, along_line(plan, here, 0.0, self.config.approach_speed_m_s))
        self._retract_home()

    def _retract_home(self) -> None:
        if self.home is None or not self.fjt_clients:
            return
        try:
            self._move(1, free_move(self._joints(1), self.home, self.config))
        except PokeError as err:
            self.get_logger().error(f"retract failed: {err}")

    def _joints(self, i: int) -> np.ndarray:
        with self.lock:
            q = self.joints[i]
        assert q is not None
        return q.copy()

    def _bias(self, window_s: float) -> np.ndarray:
        now = self._now_ns()
        with self.lock:
            recent = [f for t, f in self.forces if t >= now - int(window_s * 1e9)] or [f for _, f in self.forces]
        return np.mean(recent, axis=0) if recent else np.zeros(3)

    def _move(self, i: int, motion: Motion, guarded: bool = False) -> bool:
        """Send ``motion`` to arm ``i`` and wait; guarded: True when the force threshold cancelled it (contact)."""
        cfg = self.config
        goal = FollowJointTrajectory.Goal()
        goal.trajectory = trajectory_msg(self.kin[i].joint_names, motion)
        client = self.fjt_clients[i]
        if not client.wait_for_server(timeout_sec=5.0):
            raise PokeError(f"no trajectory controller at {self.template.format(arm=self.spec.arms[i])}")  # type: ignore[union-attr]
        bias = self._bias(max(cfg.settle_s, 0.1)) if guarded else None
        since = self._now_ns()
        handle = wait_future(client.send_goal_async(goal), 5.0, "the controller did not answer the goal")
        if not handle.accepted:
            raise PokeError(f"arm {i}: the controller rejected the goal")
        result = handle.get_result_async()

        def cancel() -> None:
            wait_future(handle.cancel_goal_async(), 5.0, "the controller did not answer the cancel")

        deadline = self._now_ns() + int((motion.duration_s + cfg.max_goal_s) * 1e9)
        while not result.done():
            if self.abort.is_set() or self._stop.is_set():
                cancel()
                raise PokeError("aborted by ~/abort")
            if bias is not None:
                with self.lock:
                    forces = [f for t, f in self.forces if t >= since]
                change = force_change(np.array(forces).reshape(-1, 3), bias)
                if change > cfg.force_limit_n:
                    cancel()
                    raise PokeError(f"force limit: {change:.1f} N > {cfg.force_limit_n} N")
                if change > cfg.force_threshold_n:
                    cancel()
                    wait_future(result, cfg.max_goal_s, "the cancelled goal did not end")
                    return True
            if self._now_ns() > deadline:
                cancel()
                raise PokeError(f"arm {i}: the goal ran past its {motion.duration_s:.1f} s + {cfg.max_goal_s} s")
            time.sleep(0.002)
        code = result.result().result.error_code
        if code != 0:
            raise PokeError(f"arm {i}: the goal failed ({code}: {result.result().result.error_string})")
        return False

    def _publish_plan(self, plan: PokePlan) -> None:
        motion = along_line(plan, 0.0, float(plan.line_s[-1]), self.config.approach_speed_m_s)
        traj = trajectory_msg(self.kin[1].joint_names, motion)
        traj.header.stamp = self.get_clock().now().to_msg()
        self.pub_traj.publish(traj)
        self.pub_marker.publish(line_marker(plan, self.kin[1], traj.header.stamp))

    def destroy_node(self) -> None:
        """Stop the worker (a running goal is cancelled), then destroy the node."""
        self._stop.set()
        self._worker.join(timeout=5.0)
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """Entry point of ``ros2 run multiscope_bringup poke_executor``."""
    import sys  # noqa: PLC0415

    rclpy.init(args=args)
    try:
        node = PokeExecutorNode()
    except (ValueError, ParameterException) as err:  # bad parameters (out of range, inconsistent): one line
        print(f"poke_executor: error: {err}", file=sys.stderr)
        try_shutdown()
        raise SystemExit(2) from None
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    try:
        while ok(context=node.context):
            executor.spin_once(timeout_sec=0.1)
            if node.shutdown_when_done and node.done.is_set():
                break
    except KeyboardInterrupt:
        pass
    finally:
        failure = node.failure
        node.destroy_node()
        try_shutdown()
    if failure:
        print(f"poke_executor: error: {failure}", file=sys.stderr)
        raise SystemExit(1)


if __name__ == "__main__":
    main()
