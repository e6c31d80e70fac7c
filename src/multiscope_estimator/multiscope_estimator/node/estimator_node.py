"""``estimator_node``: the live MultiSCOPE estimator, a lifecycle node over ``core.pipeline.EstimationPipeline``.

configure: parameters -> object models, kinematics, pipeline, publishers. activate: subscriptions (sensor data: best
effort, KEEP_LAST ``input_queue_depth``), taken in batches by a timer (``node/inbox.py``). cleanup: everything
configure made is destroyed. Each detected poke is published as a PokeEvent at once and its MultiSCOPE update runs
on a worker thread while the executor keeps receiving; the outputs carry the poke's measurement stamp. Topics are
relative (they resolve under the node's namespace: ``multiscope/...`` is ``/multiscope/...`` by default); TF goes to
``/tf`` and health to ``/diagnostics``, the standard absolute names. With ``autostart`` false the node waits for a
lifecycle manager. See the package README for topics, QoS and parameters.
"""

from __future__ import annotations

import json
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from numpy.typing import NDArray
from rclpy.lifecycle import LifecycleState, TransitionCallbackReturn
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import try_shutdown
from std_msgs.msg import String
from std_srvs.srv import Trigger

from multiscope_estimator.core.common.errors import EstimatorError
from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.pipeline import EstimationPipeline
from multiscope_estimator.core.policy.config import PRIOR_WRENCH_COV, PolicyConfig
from multiscope_estimator.core.policy.probe_touch import next_lead, past_touches, tilt_candidates
from multiscope_estimator.core.policy.ranking import facing_ee, past_contacts, past_pushes, rank, ranking_belief
from multiscope_estimator.core.policy.stopping import stop_decision
from multiscope_estimator.core.sensing.poke_detector import DetectedPoke
from multiscope_estimator.node.cell import declare_cell_parameters, read_cell
from multiscope_estimator.node.estimator_inputs import EstimatorInputs
from multiscope_estimator.node.estimator_params import declare_estimator_parameters, spec_from_parameters
from multiscope_estimator.node.outputs import next_poke, poke_event
from multiscope_estimator.node.remote_filter import RemoteFilter
from multiscope_estimator.node.result_outputs import EVENT_QOS, POSE_QOS, ResultOutputs
from multiscope_estimator.node.spin import init, spin_until_shutdown
from multiscope_estimator.node.status import InputHealth, input_status, status_messages
from multiscope_msgs.msg import EstimatorStatus, NextPoke, PokeEvent

Array = NDArray[np.float64]

FINAL_COUNTS_PREFIX = "multiscope_estimator final input counts: "
# the longest time between two drains of the input queues: past input_queue_depth / rate, a queue overflowed
LONGEST_PAUSE_PREFIX = "multiscope_estimator longest pause between input drains (s): "
RATE_WINDOW_S = 1.0  # an input's rate on /diagnostics: its messages over at least this long


class EstimatorNode(EstimatorInputs):
    """The live estimator (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("multiscope_estimator", **kwargs)
        declare_cell_parameters(self)
        declare_estimator_parameters(self)
        self.pipeline: EstimationPipeline | None = None
        self._policy = PolicyConfig()  # the ranking's settings from the parameters, set at configure
        self._worker = ThreadPoolExecutor(max_workers=1)
        self._pending: list[Future[None]] = []
        self._lock = threading.Lock()
        self._first_poke_due = False  # recommend the first poke on the next tool-arm joint state
        self.last_error = ""
        self._remote: RemoteFilter | None = None
        self.last_duration = 0.0
        self.state_code = EstimatorStatus.STATE_UNCONFIGURED
        self._made: list[tuple[str, Any]] = []  # (kind, entity) created by configure, destroyed by cleanup
        self._rate_window: tuple[float, dict[str, int]] | None = None  # its start (monotonic s) and counts then
        self._input_rates: dict[str, float] = {}  # per input, messages per second over the last full window

    # ------------------------------------------------------------------------------------------ lifecycle
    def _param(self, name: str) -> Any:
        return self.get_parameter(name).value

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load models and kinematics, build the pipeline, create publishers."""
        try:
            cell = read_cell(self)
            self.spec = spec_from_parameters(self._param, cell, self._resolve)
            self.arms, self.frames = self.spec.arms, self.spec.frames
            depth = int(self._param("input_queue_depth"))
            self._drain_period = float(self._param("input_drain_period_s"))
            if depth < 1 or not self._drain_period > 0:
                raise ValueError("input_queue_depth must be >= 1 and input_drain_period_s > 0")
            # the ranking's settings, refused here (one line, configure fails) rather than at every ranking
            self._policy = PolicyConfig(
                objective=str(self._param("next_poke_objective")),
                probe_tilts=tilt_candidates(float(self._param("probe_lead_tilt_rad"))),
            )
            self._input_qos = QoSProfile(
                depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST
            )
            # the worker process is started by the first reset, after the spec's models and settings validated
            factory = self._remote_filter if bool(self._param("update_in_process")) else None
            self.pipeline = self.spec.build(factory)
            self.models = self.pipeline.models
            self.joint_names = [k.joint_names for k in self.pipeline.kinematics]
        except (EstimatorError, OSError, ValueError, TypeError, RuntimeError, KeyError, IndexError) as err:
            self.last_error = f"configure failed: {err}"
            self.get_logger().error(self.last_error)
            return TransitionCallbackReturn.FAILURE
        self.child_frames = (str(self._param("tool_frame")), str(self._param("probe_frame")))
        pub = self._lifecycle_publisher
        self.outputs = ResultOutputs(pub, self.frames, self.child_frames, self.models)
        self.pub_status = pub(EstimatorStatus, "multiscope/status", EVENT_QOS)
        self.pub_poke = pub(PokeEvent, "multiscope/poke", EVENT_QOS)
        self.pub_next = pub(NextPoke, "multiscope/next_poke", POSE_QOS)
        self.pub_diagnostics = pub(DiagnosticArray, "/diagnostics", EVENT_QOS)
        # the spec of this run, latched, so that a recording of it can be estimated offline bit for bit
        self.pub_config = self.create_publisher(String, "multiscope/config", POSE_QOS)
        self.pub_config.publish(String(data=self.spec.to_json()))
        self._made += [
            ("publisher", self.pub_config),
            ("service", self.create_service(Trigger, "~/reset", self._on_reset)),
            ("timer", self.create_timer(1.0, self._publish_status)),
        ]
        self.state_code = EstimatorStatus.STATE_WAITING
        self._first_poke_due = True
        return super().on_configure(state)

    def _resolve(self, template: str, arm: str) -> str:
        """The full name of an input topic template for ``arm`` (relative names under this node's namespace)."""
        return str(self.resolve_topic_name(template.format(arm=arm)))

    def _lifecycle_publisher(self, msg_type: Any, topic: str, qos: QoSProfile) -> Any:
        publisher = self.create_lifecycle_publisher(msg_type, topic, qos)
        self._made.append(("lifecycle_publisher", publisher))
        return publisher

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy what configure made: publishers, service, timer, the pipeline and the worker process."""
        self.wait_idle()
        for kind, entity in reversed(self._made):
            getattr(self, f"destroy_{kind}")(entity)
        self._made.clear()
        if self._remote is not None:
            self._remote.close()
            self._remote = None
        self.pipeline = None
        self.state_code = EstimatorStatus.STATE_UNCONFIGURED
        return super().on_cleanup(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Shut down from any state: unsubscribe and free as cleanup does."""
        self._unsubscribe()
        if self._made:
            self.on_cleanup(state)
        return TransitionCallbackReturn.SUCCESS

    def _restart_worker(self, poke: DetectedPoke, why: str) -> ActionResult:
        """A new worker process, brought to the state before ``poke`` by replaying the earlier pokes, then ``poke``.

        The filter is deterministic for its seed and inputs, so the replayed state and every later estimate are the
        ones the dead worker would have given (``tests/test_node_outputs.py``).
        """
        assert self.pipeline is not None
        assert self._remote is not None
        done = self.pipeline.pokes[: len(self.pipeline.results)]
        self._count("update", "worker_restarted", f"{why}; restarting it and replaying {len(done)} poke(s)")
        self._remote.close()
        self._remote = None
        self.pipeline.filter = self._remote_filter()
        for earlier in done:
            self.pipeline.filter.update(earlier.poke)
        return self.pipeline.update(poke)

    def _remote_filter(self) -> RemoteFilter:
        if self._remote is None:
            self._remote = RemoteFilter(self.spec.to_json())
        return self._remote.fresh()

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Subscribe to both arms' joint states and wrenches (``EstimatorInputs._subscribe``)."""
        self._subscribe()
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Unsubscribe (outputs stop with the lifecycle publishers)."""
        self._unsubscribe()
        return super().on_deactivate(state)

    def _on_tool_joint_state(self, t_ns: int, q: Array) -> None:
        """On the first tool-arm joint state of an estimation, rank the prior for the first poke (off the inputs)."""
        if self._first_poke_due and bool(self._param("next_poke")):
            self._first_poke_due = False
            with self._lock:  # on the update worker: in order with the updates, off the input path
                self._pending.append(self._worker.submit(self._publish_first_poke, t_ns, q))

    def _handle(self, pokes: list[DetectedPoke]) -> None:
        for poke in pokes:
            self._publish_poke(poke)
            with self._lock:
                self._pending.append(self._worker.submit(self._update, poke))

    # ------------------------------------------------------------------------------------------ outputs
    def _publish_poke(self, poke: DetectedPoke) -> None:
        assert self.pipeline is not None
        self.pub_poke.publish(poke_event(poke, len(self.pipeline.pokes) - 1, self.frames))

    def _update(self, poke: DetectedPoke) -> None:
        assert self.pipeline is not None
        self.state_code = EstimatorStatus.STATE_UPDATING
        t0 = time.perf_counter()
        try:
            try:
                result = self.pipeline.update(poke)
            except RuntimeError as err:
                if self._remote is None or self._remote.alive:
                    raise
                result = self._restart_worker(poke, str(err))
        except Exception as err:  # a failed update must not kill the node; it is reported and counted
            self._count("update", "update_failed", str(err))
            self.last_error = f"update failed: {err}"
            self.state_code = EstimatorStatus.STATE_ERROR
            return
        self.last_duration = time.perf_counter() - t0
        self.outputs.publish(result)
        if bool(self._param("next_poke")):
            try:
                self._publish_next_poke(result, poke)
            except Exception as err:  # a failed ranking must not stop the estimation
                self._count("update", "next_poke_failed", str(err))
        self.state_code = EstimatorStatus.STATE_WAITING
        self._publish_status()

    def _publish_next_poke(self, res: ActionResult, poke: DetectedPoke) -> None:
        """Rank candidate pokes after ``res`` (its tool particles, ``ranking_belief``) and publish the best."""
        poses, weights = ranking_belief(res, self._policy)
        self._publish_ranking(res.stamp_ns, poke.poke.w_T_ee[0], poses, weights, poke.poke.wrench_cov[0])

    def _publish_first_poke(self, stamp: int, q_tool: Array) -> None:
        """The recommendation before any poke: the prior's particles, ranked at the tool arm's pose ``q_tool``.

        Published once per estimation (after configure and each reset), on the first tool-arm joint state, so an
        operator, or ``sim_node --policy active``, has the first poke from the estimator as well as the later ones.
        """
        assert self.pipeline is not None
        if self.pipeline.results:  # a poke came first: its update already recommended
            return
        try:
            poses, _ = self.pipeline.prior_particles()
            w_t_ee = self.pipeline.kinematics[0].fk(q_tool)
            self._publish_ranking(stamp, w_t_ee, poses, np.full(len(poses), 1.0 / len(poses)), PRIOR_WRENCH_COV)
        except Exception as err:  # a failed ranking must not stop the estimation
            self._count("update", "next_poke_failed", str(err))

    def _publish_ranking(self, stamp: int, w_t_ee: Array, poses: Array, weights: Array, cov: Array) -> None:
        """Rank candidate pokes for tool particles ``poses``, the tool arm's EE at ``w_t_ee``; publish the best."""
        assert self.pipeline is not None
        probe_base = self.pipeline.kinematics[1].world_T_base[:3, 3]
        # towards the probe arm's side, or all round where the tool arm turns the tool for the probe to reach
        every_side = bool(self._param("recommend_every_side"))
        facing = None if every_side else facing_ee(w_t_ee, w_t_ee[:3, 3], probe_base)
        config = self._policy
        results = self.pipeline.results
        args = (poses, weights, cov, config, facing, past_contacts(results), past_pushes(results))
        # in the worker process where there is one (off the GIL of the 1 kHz inputs), the same function either way
        ranking = self._remote.rank(*args) if self._remote is not None else rank(self.models[0], *args)
        lead = next_lead(past_touches(results), config.probe_tilts)
        stop = stop_decision(ranking, results, config)
        self.pub_next.publish(next_poke(ranking, stamp, self.frames[0], lead, stop))

    def _publish_status(self) -> None:
        if self.pipeline is None:
            return
        st, diag = status_messages(
            self.get_clock().now().to_msg(),
            self.get_name(),
            self.arms,
            self.state_code,
            self.pipeline.results,
            self.last_duration,
            self.received,
            self.rejected_inputs,
            {**self.reasons, **self.pipeline.rejected},
            self.last_error,
        )
        diag.status += self._input_statuses()
        try:
            self.pub_status.publish(st)
            self.pub_diagnostics.publish(diag)
        except Exception as err:  # publishing while inactive is refused by lifecycle publishers
            self.get_logger().debug(f"status not published: {err}")

    def _input_statuses(self) -> list[Any]:
        """One DiagnosticStatus per input topic (``node/status.py``).

        The rates are counts over at least ``RATE_WINDOW_S``: the status also goes out right after each update (on
        the update worker), and a window that short would read a burst or a gap as the input's rate.
        """
        now = time.monotonic()
        if self._rate_window is None or now - self._rate_window[0] >= RATE_WINDOW_S:
            if self._rate_window is not None:
                start, counts = self._rate_window
                self._input_rates = {k: (n - counts.get(k, 0)) / (now - start) for k, n in self.received.items()}
            self._rate_window = (now, dict(self.received))
        stale_s = float(self._param("input_stale_s"))
        out = []
        for key, topic in self.input_topics().items():
            seen = self.last_received.get(key)
            health = InputHealth(
                topic=topic,
                received=self.received.get(key, 0),
                rate_hz=self._input_rates.get(key, 0.0),
                age_s=None if seen is None else now - seen,
                active_s=None if self.activated_at is None else now - self.activated_at,
                last_stamp_ns=self.last_stamp_ns.get(key),
            )
            out.append(input_status(key, health, stale_s, "/".join(self.arms)))
        return out

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            pending = list(self._pending)
            self._pending.clear()
        for f in pending:
            f.result()
        assert self.pipeline is not None
        self.pipeline.reset()
        self._first_poke_due = True
        try:
            self.outputs.clear_markers()
        except Exception as err:  # inactive: nothing is drawn to clear
            self.get_logger().debug(f"markers not cleared: {err}")
        response.success = True
        response.message = "estimation reset"
        return response

    def wait_idle(self, timeout: float = 60.0) -> bool:
        """Block until every submitted update has finished (for tests and shutdown)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                if all(f.done() for f in self._pending):
                    return True
            time.sleep(0.05)
        return False

    def destroy_node(self) -> None:
        """Finish the running update, then destroy."""
        self._worker.shutdown(wait=True)
        if self._remote is not None:
            self._remote.close()
            self._remote = None
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """Entry point of ``ros2 run multiscope_estimator estimator_node``.

    With ``autostart`` (the default) it configures and activates itself and exits 1 with a one-line error when
    configuration fails; otherwise it waits in ``unconfigured`` for a lifecycle manager. SIGINT and SIGTERM end it
    cleanly.
    """
    init(args=args)
    node = EstimatorNode()
    if bool(node.get_parameter("autostart").value):
        if node.trigger_configure() != TransitionCallbackReturn.SUCCESS:
            node.destroy_node()
            try_shutdown()
            raise SystemExit(1)
        node.trigger_activate()
    try:
        spin_until_shutdown(node)
    finally:
        try:
            node._drain()  # what is still queued counts as received
        except Exception as err:  # the context may be gone already (a signal shut it down)
            node.get_logger().warning(f"inputs still queued at shutdown not read: {err}")
        # the final per-input receive counts, one JSON line: what a supervisor compares with a recording (the last
        # 1 Hz status can be up to a second stale)
        print(FINAL_COUNTS_PREFIX + json.dumps(dict(sorted(node.received.items()))), flush=True)
        print(f"{LONGEST_PAUSE_PREFIX}{node.longest_drain_pause_s:.4f}", flush=True)
        node.destroy_node()
        try_shutdown()


if __name__ == "__main__":
    main()
