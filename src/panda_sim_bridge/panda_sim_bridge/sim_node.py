"""``sim_node``: PandaSim behind the topics of the Franka drivers, in sim time.

Per arm ``<arm>``: ``/<arm>/joint_states`` (sensor_msgs/JointState) and
``/<arm>/franka_robot_state_broadcaster/external_wrench_in_stiffness_frame`` (geometry_msgs/WrenchStamped, frame
``<arm>_grasptarget``, libfranka sign), best effort at ``publish_rate``; ``/<arm>/robot_description``
(std_msgs/String) and ``/<arm>/base_pose`` (geometry_msgs/PoseStamped in ``world``), transient local. Also ``/clock``,
``/sim/ground_truth/{tool,probe}`` (PoseStamped in the holding arm's EE frame, transient local) and ``/sim/poke``
(multiscope_msgs/PokeEvent per executed poke). TF as robot_state_publisher and a static mounting publish it: each
arm's movable joints on ``/tf`` at ``tf_rate`` (Hz, sim time), its fixed joints and ``world -> <arm>_link0`` on
``/tf_static``. Service ``~/poke`` (multiscope_msgs/srv/Poke) runs pokes on request; ``actions`` > 0 runs that many
at start (``-1``: until the estimator's stopping rule, at most ``MAX_AUTO_POKES``).

``policy``: how the pokes after the first are chosen. ``spread`` (default) and ``random``: the simulator's own planner
(novel directions / any reachable poke). ``active``: the estimator's recommendation on ``multiscope/next_poke``
(``multiscope_msgs/NextPoke``, tool EE frame), executed as a real cell would: the probe moves along the recommended
line until it touches the true tool (``actions.plan_line_action``), leading with the probe point the recommendation
names (``probe_lead``; the tip's end where it cannot); the next recommendation in the ranking when one is
unreachable, the planner's poke when none arrives within ``recommendation_timeout_s``. The first poke too: the
estimator ranks its prior's particles on the first tool-arm joint state it receives.

``controllers`` (default false): serve each arm's ``FollowJointTrajectory`` at
``/<arm>/<controller_name>/follow_joint_trajectory`` (``controllers.py``; franka_ros2's ``fr3_arm_controller``)
and make no poke of its own (``actions`` must be 0): the arms move only as their goals command, and the probe
touches the tool where its commanded path meets it (``core/touch.py``).

``fidelity``: ``ideal`` (default: the estimator's own model), ``cell`` (friction, a compliant grasp, a Franka's
wrench estimate at 1 kHz, encoder noise, a probe-arm base off what ``/tf_static`` and ``base_pose`` say, objects as
made; ``core/fidelity.py``) or deviations joined by ``+``; ``publish_rate`` 0 (default) is the fidelity's rate.
"""

from __future__ import annotations

import dataclasses
import json
import threading
import time
from collections import deque
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import ok, try_shutdown
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from multiscope_estimator.core.common.errors import EstimatorError
from multiscope_estimator.node.boundary import to_time
from multiscope_estimator.node.tf import tf_message, transform_msg
from multiscope_msgs.msg import NextPoke, PokeEvent
from multiscope_msgs.srv import Poke
from panda_sim_bridge.controllers import ArmControllers
from panda_sim_bridge.core.actions import (
    LINE_SWEEP_AFTER,
    LINE_SWEEP_FIRST,
    LINE_SWEEP_M,
    TURN_TOOL,
    ActionError,
    PokeAction,
    plan_action,
    plan_first_line_action,
    plan_named_action,
    plan_sequence,
    sequence_observability,
    start_poke,
)
from panda_sim_bridge.core.cell_effects import arm_as_it_stands
from panda_sim_bridge.core.config import SimConfig
from panda_sim_bridge.core.coupled import base_matrix
from panda_sim_bridge.core.fidelity import CELL_STREAM, control_rate_hz, fidelity_named
from panda_sim_bridge.core.sim import PandaSim
from panda_sim_bridge.core.tf_tree import ArmTree
from panda_sim_bridge.core.touch import DEFAULT_STIFFNESS_N_PER_M
from panda_sim_bridge.core.urdf import WRENCH_TOPIC, ee_frame, joint_names, prefixed_urdf
from panda_sim_bridge.sim_setup import LATCHED_QOS, arm_config, parse_named, publish_cell

SENSOR_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
EVENT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
MAX_AUTO_POKES = 8
POLICIES = ("spread", "random", "active")


class SimNode(Node):
    """Thin rclpy layer: parameters -> SimConfig, a simulation thread, publishers and the poke service."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("sim_node", **kwargs)
        p = self.declare_parameter
        arm_names = (p("tool_arm", "panda_1").value, p("probe_arm", "panda_2").value)
        bases = (p("tool_arm_base", [0.0, 0.0, 0.0, 0.0]).value, p("probe_arm_base", [1.0, 0.0, 0.0, np.pi]).value)
        home = p("home", [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]).value
        # how far the cell departs from the estimator's model (core/fidelity.py): ideal, cell, or deviations a+b
        fidelity = fidelity_named(str(p("fidelity", "ideal").value))
        self.seed = int(p("seed", 0).value)
        cell_rng = np.random.default_rng([self.seed, CELL_STREAM])
        told = (arm_config(arm_names[0], bases[0], home), arm_config(arm_names[1], bases[1], home))
        rate = int(p("publish_rate", 0).value)  # Hz; 0: the fidelity's (a Franka's 1 kHz where its wrench is modelled)
        config = SimConfig(
            arms=(told[0], arm_as_it_stands(told[1], fidelity.base_residual, cell_rng)),
            tool=p("tool", "wrench").value,
            probe=p("probe", "probe").value,
            tool_pose=tuple(p("tool_pose", [0.0, 0.0, 0.0]).value),
            probe_pose=tuple(p("probe_pose", [0.0, 0.0, 0.0]).value),
            physics_rate=p("physics_rate", 1000).value,
            control_rate=rate if rate > 0 else control_rate_hz(fidelity),
            noise_percent=p("noise_percent", 0.0).value,
            fidelity=fidelity,
        )
        self.real_time_factor = float(p("real_time_factor", 1.0).value)
        self.initial_actions = int(p("actions", 5).value)
        self.policy = str(p("policy", "spread").value)
        if self.policy not in POLICIES:
            raise ValueError(f"policy must be one of {', '.join(POLICIES)}, got {self.policy!r}")
        self.recommendation_timeout = float(p("recommendation_timeout_s", 30.0).value)
        self.turn_tool = bool(p("turn_tool", TURN_TOOL).value)  # the planner may turn the tool between pokes
        self.auto = self.initial_actions < 0
        if self.auto:
            self.initial_actions = MAX_AUTO_POKES
        self.recommendations: list[Any] = []
        self.create_subscription(NextPoke, str(p("next_poke_topic", "/multiscope/next_poke").value),
                                 self.recommendations.append, LATCHED_QOS)  # fmt: skip
        self.shutdown_when_done = bool(p("shutdown_when_done", False).value)
        self.tf_period_ns = int(1e9 / float(p("tf_rate", 50.0).value))
        self.start_delay = float(p("start_delay_s", 0.0).value)  # let recorders discover the topics first
        self.wait_for_subscribers = int(p("wait_for_subscribers", 0).value)  # ... or wait until N subscribed
        # named actions: JSON {"name": [x, y, z, nx, ny, nz]} of tool points and outward normals (tool frame, m);
        # "action_sequence" runs such names at start instead of ``actions`` seeded draws
        self.named = parse_named(str(p("named_actions", "{}").value))
        sequence = [str(s) for s in p("action_sequence", [""]).value if s]
        rng = np.random.default_rng(self.seed)
        self.plan_rng = np.random.default_rng(int(rng.integers(2**31)))
        self.sim = PandaSim(config, np.random.default_rng(int(rng.integers(2**31))), cell_rng=cell_rng)
        self.arms = list(arm_names)
        self.frames = [ee_frame(a) for a in self.arms]
        self.names = [joint_names(a) for a in self.arms]
        self.pub_js = [self.create_publisher(JointState, f"/{a}/joint_states", SENSOR_QOS) for a in self.arms]
        self.pub_w = [self.create_publisher(WrenchStamped, WRENCH_TOPIC.format(arm=a), SENSOR_QOS) for a in self.arms]
        self.pub_clock = self.create_publisher(Clock, "/clock", SENSOR_QOS)
        self.pub_poke = self.create_publisher(PokeEvent, "/sim/poke", EVENT_QOS)
        self.trees = [ArmTree(prefixed_urdf(a)) for a in self.arms]
        self.pub_tf, self._latched = publish_cell(
            self, self.sim, self.arms, self.frames, self.trees, [base_matrix(a) for a in told]
        )
        self._next_tf_ns = 0
        unknown = [s for s in sequence if s not in self.named]
        if unknown:
            raise ValueError(f"action_sequence names unknown actions: {unknown}")
        self.requests: deque[int | list[str]] = deque()
        if sequence:
            self.requests.append(sequence)
        elif self.initial_actions > 0:
            self.requests.append(self.initial_actions)
        # every poke made, with the tool presentation it was made in (novelty, observability, recommendations)
        self._done: list[PokeAction] = []
        self.create_service(Poke, "~/poke", self._on_poke)
        self.controllers: ArmControllers | None = None
        if bool(p("controllers", False).value):
            if self.requests:
                raise ValueError("controllers: true makes no poke of its own: set actions to 0")
            stiffness = float(p("contact_stiffness", DEFAULT_STIFFNESS_N_PER_M).value)  # N/m, core/touch.py
            if not stiffness > 0:
                raise ValueError(f"contact_stiffness must be > 0 N/m, got {stiffness}")
            name = str(p("controller_name", "fr3_arm_controller").value)
            self.controllers = ArmControllers(self, self.sim, self.arms, self.names, name, stiffness)
        self.done = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _on_poke(self, request: Poke.Request, response: Poke.Response) -> Poke.Response:
        if self.controllers is not None:
            response.success = False
            response.message = "controllers: true: the arms move only as their trajectory goals command"
            return response
        if request.action_names:
            unknown = [n for n in request.action_names if n not in self.named]
            response.success = not unknown
            response.message = f"unknown action(s): {unknown}" if unknown else f"queued {list(request.action_names)}"
            if not unknown:
                self.requests.append(list(request.action_names))
            response.actions_done = len(self.sim.pokes)
            return response
        if request.count < 1:
            response.success = False
            response.message = "count must be >= 1"
            return response
        self.requests.append(int(request.count))
        response.success = True
        response.message = f"queued {request.count} poke(s)"
        response.actions_done = len(self.sim.pokes)
        return response

    def _publish(self) -> None:
        t_ns = self.sim.time_ns
        clock = Clock()
        clock.clock = to_time(t_ns)
        self.pub_clock.publish(clock)
        positions = []
        for i in range(2):
            s = self.sim.sample(i)
            positions.append(s.position)
            js = JointState()
            js.header.stamp = to_time(t_ns)
            js.name = self.names[i]
            js.position, js.velocity, js.effort = s.position.tolist(), s.velocity.tolist(), s.effort.tolist()
            self.pub_js[i].publish(js)
            w = WrenchStamped()
            w.header.stamp = to_time(t_ns)
            w.header.frame_id = self.frames[i]
            f = w.wrench.force
            tq = w.wrench.torque
            f.x, f.y, f.z, tq.x, tq.y, tq.z = (float(v) for v in s.wrench_franka)
            self.pub_w[i].publish(w)
        if t_ns >= self._next_tf_ns:
            self._next_tf_ns = t_ns + self.tf_period_ns
            stamp = to_time(t_ns)
            moving = [
                transform_msg(m, stamp, e.parent, e.child)
                for i, tree in enumerate(self.trees)
                for e, m in tree.transforms(positions[i], moving=True)
            ]
            self.pub_tf.publish(tf_message(moving))

    def _step(self) -> None:
        if self.controllers is not None:
            self.controllers.step()
        self.sim.step_control()
        self._publish()

    def _loop(self) -> None:
        period = 1.0 / self.sim.config.control_rate
        next_wall = time.monotonic()
        n_pokes = 0

        def paced_step() -> None:
            nonlocal next_wall
            self._step()
            if self.real_time_factor > 0:
                next_wall += period / self.real_time_factor
                delay = next_wall - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                else:
                    next_wall = time.monotonic()

        if self._stop.wait(self.start_delay):
            return
        deadline = time.monotonic() + 60.0
        while self.wait_for_subscribers > 0 and time.monotonic() < deadline:
            pubs = [*self.pub_js, *self.pub_w]
            if all(pub.get_subscription_count() >= self.wait_for_subscribers for pub in pubs):
                break
            if self._stop.wait(0.1):
                return
        next_wall = time.monotonic()
        for _ in range(round(0.5 * self.sim.config.control_rate)):  # settle the arms
            if self._stop.is_set():
                return
            paced_step()
        while not self._stop.is_set():
            if self.requests:
                request = self.requests.popleft()
                for item in self._items(request):
                    action: PokeAction | None
                    try:
                        if isinstance(item, PokeAction):
                            action = item
                        elif isinstance(item, str):
                            v = self.named[item]
                            action = plan_named_action(self.sim, np.array(v[:3]), np.array(v[3:]))
                        else:
                            action = self._choose(paced_step)
                    except ActionError as err:
                        self.get_logger().error(f"poke skipped: {err}")
                        continue
                    if action is None:
                        self.get_logger().info("the estimator's stopping rule: no further pokes")
                        break
                    if action.q_tool is None:  # made with the tool as it is
                        action = dataclasses.replace(action, q_tool=self.sim.tool_target)
                    self._done.append(action)
                    start_poke(self.sim, action)
                    while self.sim.busy and not self._stop.is_set():
                        paced_step()
                    for rec in self.sim.pokes[n_pokes:]:
                        ev = PokeEvent()
                        ev.header.stamp = to_time(rec.end_ns)
                        ev.index = rec.index
                        ev.start = to_time(rec.contact_start_ns)
                        ev.end = to_time(rec.contact_end_ns)
                        ev.tool_frame_id, ev.probe_frame_id = self.frames
                        self.pub_poke.publish(ev)
                    n_pokes = len(self.sim.pokes)
                self._log_observability()
                if not self.requests:
                    self.done.set()
            else:
                paced_step()  # keep time and topics flowing while idle

    def _items(self, request: Any) -> list[Any]:
        """What a request runs: its names, or for a count a planned sequence or turns to choose (None).

        Under ``spread`` a count is planned as one sequence, re-planned while degenerate (``plan_sequence``).
        """
        if not isinstance(request, int):
            return list(request)
        if self.policy != "spread" or request <= 0:
            return [None] * max(0, request)
        try:
            seq = plan_sequence(self.sim, request, self.plan_rng, self.turn_tool, previous=self._done)
        except ActionError as err:
            self.get_logger().error(f"pokes skipped: {err}")
            return []
        self.get_logger().info(
            f"planned {request} pokes ({seq.attempts} sequence(s) planned): tool observability "
            f"{seq.observability.tool_worst_std_m * 1000:.2f} mm (linearised std, least observable direction)"
        )
        return list(seq.actions)

    def _log_observability(self) -> None:
        """The observability of every poke made so far (``core.observability``, at the true grasps)."""
        if not self._done:
            return
        obs = sequence_observability(self.sim, self._done)
        self.get_logger().info(f"observability of the {len(self._done)} pokes so far: {json.dumps(obs.summary())}")

    def _choose(self, step: Any) -> PokeAction | None:
        """The next poke under ``policy``; None when the estimator says stop (``actions: -1``)."""
        if self.policy == "random":
            return plan_action(self.sim, self.plan_rng, turn_tool=self.turn_tool)
        if self.policy == "active":
            wanted = len(self._done) + 1  # the first from the estimator's prior, then one per estimated poke
            deadline = time.monotonic() + self.recommendation_timeout
            while len(self.recommendations) < wanted and time.monotonic() < deadline and not self._stop.is_set():
                step()  # time and topics keep flowing while the estimator updates
            if len(self.recommendations) >= wanted:
                rec = self.recommendations[-1]
                if rec.stop and self.auto:
                    return None
                points = np.array([[p.x, p.y, p.z] for p in rec.ranked_points]).reshape(-1, 3)
                approaches = np.array([[a.x, a.y, a.z] for a in rec.ranked_approaches]).reshape(-1, 3)
                sweep = LINE_SWEEP_FIRST if len(self._done) >= LINE_SWEEP_AFTER else 0
                lead = np.array([rec.probe_lead.x, rec.probe_lead.y, rec.probe_lead.z])
                lead_ee = lead / np.linalg.norm(lead) if np.linalg.norm(lead) > 0.5 else None  # zeros: the default
                action = plan_first_line_action(
                    self.sim, points, approaches, self.turn_tool, LINE_SWEEP_M, sweep, lead_ee
                )
                if action is not None:
                    self.get_logger().info(f"poke {len(self._done) + 1}: along the estimator's recommended line")
                    return action
                self.get_logger().warning("no recommended poke is reachable: the planner's")
            else:
                self.get_logger().warning(f"no recommendation within {self.recommendation_timeout} s: the planner's")
        normals = [a.normal_obj for a in self._done]
        return plan_action(self.sim, self.plan_rng, normals, turn_tool=self.turn_tool)

    def destroy_node(self) -> None:
        """Stop the simulation thread, then destroy the node."""
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.sim.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """Entry point of ``ros2 run panda_sim_bridge sim_node``."""
    import sys  # noqa: PLC0415

    rclpy.init(args=args)
    try:
        node = SimNode()
    except (ValueError, OSError, RuntimeError, EstimatorError) as err:  # bad parameters: one line, no traceback
        print(f"sim_node: error: {err}", file=sys.stderr)
        try_shutdown()
        raise SystemExit(2) from None
    executor = MultiThreadedExecutor(num_threads=4)  # a running trajectory goal blocks one thread until it ends
    executor.add_node(node)
    try:
        while ok(context=node.context):
            executor.spin_once(timeout_sec=0.1)
            if node.shutdown_when_done and node.done.is_set():
                break
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        try_shutdown()


if __name__ == "__main__":
    main()
