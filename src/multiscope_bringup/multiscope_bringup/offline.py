"""Offline estimation straight from a bag, without DDS, through the live node's ``EstimationPipeline``.

A bag the estimator recorded carries its spec (``/multiscope/config``: topics, frames, URDFs, bases, settings) and is
estimated with exactly that pipeline. Any other bag (real drivers, the simulator alone) is described by a
``bag_cell.BagCell`` (the cell's parameter file and/or flags) completed from the bag: URDFs from
``robot_description``, bases from ``/tf_static``. Per arm the joint states and wrenches go to the pipeline in
log-time order; given the same bag and seed the estimates are bit-identical to a live run that received every message.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rosbags.highlevel import AnyReader
from scipy.spatial.transform import Rotation

from multiscope_bringup.bag import BagError, first_message, typestore
from multiscope_bringup.bag_cell import BagCell, CellError, read_cell_topics, spec_from_bag
from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.pipeline import PipelineConfig
from multiscope_estimator.core.spec import EstimatorSpec
from multiscope_estimator.node.boundary import InputRejectedError, joint_positions, stamp_ns, wrench_array

Array = NDArray[np.float64]


@dataclass(frozen=True)
class OfflineResult:
    """Results per detected poke, the rejections counted, and message counts per topic."""

    results: list[ActionResult]
    rejected: dict[str, int]
    counts: dict[str, int]
    ground_truth: dict[str, Array]
    warnings: tuple[str, ...] = ()


def check_definitions(reader: Any, store: Any) -> None:
    """Raise ``BagError`` when a bag's ``multiscope_msgs`` definitions differ from this workspace's."""
    from rosbags.typesys import get_types_from_msg  # noqa: PLC0415

    for conn in reader.connections:
        if not conn.msgtype.startswith("multiscope_msgs/") or conn.msgtype not in store.fielddefs:
            continue
        text = getattr(conn.msgdef, "data", "") or ""
        own = text.split("=" * 80)[0]
        try:
            theirs = get_types_from_msg(own, conn.msgtype).get(conn.msgtype)
        except Exception as err:  # rosbags raises its own parse errors
            raise BagError(f"topic {conn.topic}: unreadable definition of {conn.msgtype}: {err}") from err
        if theirs != store.fielddefs[conn.msgtype]:
            raise BagError(
                f"topic {conn.topic}: the bag's {conn.msgtype} differs from this workspace's definition "
                "(recorded with another version of multiscope_msgs)"
            )


def _open(bag: Path, store: Any, scratch: list[Path]) -> tuple[Any, tuple[str, ...]]:
    """An open AnyReader on ``bag``; an unfinalised or truncated MCAP is read up to its last complete chunk."""
    try:
        reader = AnyReader([bag], default_typestore=store)
        reader.open()
        return reader, ()
    except Exception as err:  # rosbags raises several types for corrupt input
        first = err
    import tempfile  # noqa: PLC0415

    from multiscope_bringup.recover import recover_bag  # noqa: PLC0415

    tmp = Path(tempfile.mkdtemp(prefix="multiscope-recovered-"))
    scratch.append(tmp)
    try:
        counts = recover_bag(bag, tmp / "bag")
        if not counts:
            raise BagError(f"cannot read bag {bag}: {first}")
        reader = AnyReader([tmp / "bag"], default_typestore=store)
        reader.open()
    except BagError:
        raise
    except Exception as err:  # neither a bag nor a recoverable MCAP prefix
        raise BagError(f"cannot read bag {bag}: {first}") from err
    note = (
        f"bag {bag} is truncated or was not finalised ({first}); read its {sum(counts.values())} complete messages "
        "up to the last complete chunk"
    )
    return reader, (note,)


def count_pokes(bag: Path) -> int:
    """Pokes recorded in a bag (``/sim/poke`` or else ``/multiscope/poke``); raises ``BagError`` if unreadable."""
    if not bag.exists():
        raise BagError(f"bag not found: {bag}")
    try:
        with AnyReader([bag], default_typestore=typestore()) as reader:
            counts = {c.topic: c.msgcount for c in reader.connections}
    except Exception as err:  # rosbags raises several types for corrupt input
        raise BagError(f"cannot read bag {bag}: {err}") from err
    return int(counts.get("/sim/poke", counts.get("/multiscope/poke", 0)))


def estimate_bag(
    bag: Path,
    tool: str,
    probe: str,
    cell: BagCell | None = None,
    config: PipelineConfig | None = None,
    on_result: Callable[[ActionResult], None] | None = None,
) -> OfflineResult:
    """Run the pipeline over ``bag``; raises ``BagError`` (one line) when the bag is unusable.

    ``cell`` describes a bag without the estimator's spec (default: the simulated cell); ``config.seed`` overrides
    the seed of a recorded spec.
    """
    if not bag.exists():
        raise BagError(f"bag not found: {bag}")
    cfg = config or PipelineConfig()
    scratch: list[Path] = []
    store = typestore()
    reader, warnings = _open(bag, store, scratch)
    try:
        check_definitions(reader, store)
        by_topic = {c.topic: c for c in reader.connections}
        cell = cell or BagCell()
        spec: EstimatorSpec | None = None
        if "/multiscope/config" in by_topic:
            # the estimator's own spec of the recorded run: the identical pipeline
            spec = EstimatorSpec.from_json(first_message(reader, by_topic["/multiscope/config"]).data)
            if config is not None:
                spec = dataclasses.replace(spec, seed=config.seed)
            if not spec.joint_state_topics:  # recorded before specs named their topics: the simulator's names
                js_topics, w_topics = BagCell(arms=spec.arms).topics()
                spec = dataclasses.replace(spec, joint_state_topics=tuple(js_topics), wrench_topics=tuple(w_topics))
            needed = [*spec.joint_state_topics, *spec.wrench_topics]
        else:
            js_topics, w_topics = cell.topics()
            needed = [*js_topics, *w_topics]
        missing = [t for t in needed if t not in by_topic]
        if missing:  # checked before the cell is resolved: a wrong topic is the likelier mistake than a URDF
            raise BagError(f"bag {bag} lacks required topic(s): {', '.join(missing)}")
        if spec is None:
            latched, statics = read_cell_topics(reader, by_topic, cell)
            try:
                spec = spec_from_bag(cell, latched, statics, tool, probe, cfg.seed)
            except CellError as err:
                raise BagError(f"bag {bag}: {err}") from err
        pipeline = spec.build()
        kin = pipeline.kinematics
        names = [kin[i].joint_names for i in range(2)]
        streams = {t: ("js", i) for i, t in enumerate(spec.joint_state_topics)}
        streams.update({t: ("w", i) for i, t in enumerate(spec.wrench_topics)})
        counts: dict[str, int] = {}
        conns = [by_topic[t] for t in streams]
        rejected: dict[str, int] = {}
        for conn, _, raw in reader.messages(connections=conns):
            kind, arm = streams[conn.topic]
            msg: Any = reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            try:  # the live node's own boundary checks, so that both reject the same messages
                if kind == "js":
                    done = pipeline.feed_joint_state(arm, stamp_ns(msg), joint_positions(msg, names[arm]))
                else:
                    w = wrench_array(msg, spec.frames[arm], spec.max_force)
                    done = pipeline.feed_wrench(arm, stamp_ns(msg), w)
            except InputRejectedError as rej:
                rejected[rej.reason] = rejected.get(rej.reason, 0) + 1
                continue
            for poke in done:
                res = pipeline.update(poke)
                if on_result is not None:
                    on_result(res)
        truth = {}
        for obj in ("tool", "probe"):
            gt_conn = by_topic.get(f"/sim/ground_truth/{obj}")
            if gt_conn is not None:
                m = first_message(reader, gt_conn)
                q = m.pose.orientation
                theta = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_rotvec()[1]
                truth[obj] = np.array([m.pose.position.x, m.pose.position.z, theta])
        return OfflineResult(pipeline.results, {**rejected, **pipeline.rejected}, counts, truth, warnings)
    finally:
        reader.close()
        import shutil  # noqa: PLC0415

        for tmp in scratch:
            shutil.rmtree(tmp, ignore_errors=True)
