"""The cell of a bag that carries no estimator spec: a recording of real drivers, estimated offline.

Where the estimator ran live, its bag holds ``/multiscope/config`` (the exact spec) and nothing here is needed.
Otherwise the cell is described as the live node's parameters describe it (``multiscope_estimator.node.cell``): a
parameter file (its ``/**`` section, then the estimator's own: ``/**/multiscope_estimator``, which a node matches
under any namespace, or ``/multiscope_estimator``) and/or flags give arm names, topic and frame templates and URDF
files, and the estimator's own settings (objects, detector, filter; a key the node does not declare is refused);
what the bag itself holds completes it:

- URDF: the ``*_arm_urdf`` file, else the bag's ``/<arm>/robot_description`` (robot_state_publisher latches it);
- base pose: ``world_frame -> base_frame`` composed from the bag's ``/tf_static`` (any chain of static transforms),
  else ``base_frame`` itself when it is the world frame, else the ``*_arm_base`` parameter, else the simulator's
  ``/<arm>/base_pose``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.se3 import base_matrix
from multiscope_estimator.core.spec import EstimatorSpec
from multiscope_estimator.node.cell import JOINT_STATE_TOPIC, WRENCH_TOPIC

Array = NDArray[np.float64]
ROLES = ("tool", "probe")
MAX_PARAMS_BYTES = 1_000_000
# the estimator's own section of a parameter file: any namespace (ROS 2's wildcard), the root one, the bare name
NODE_SECTIONS = ("/**/multiscope_estimator", "/multiscope_estimator", "multiscope_estimator")


class CellError(ValueError):
    """The bag and the given parameters do not describe a cell (one line)."""


@dataclass(frozen=True)
class BagCell:
    """The cell parameters that offline estimation of a spec-less bag needs (defaults: the simulated cell)."""

    arms: tuple[str, str] = ("panda_1", "panda_2")
    joint_state_topic: str = JOINT_STATE_TOPIC
    wrench_topic: str = WRENCH_TOPIC
    ee_frame: str = "{arm}_grasptarget"
    base_frame: str = "{arm}_link0"
    world_frame: str = "world"
    namespace: str = "/"
    urdf_files: tuple[str, str] = ("", "")
    bases: tuple[tuple[float, ...], ...] = field(default_factory=tuple)  # *_arm_base values, when given
    # the estimator's parameters the file gives (name, value), as the live node would read them
    estimator: tuple[tuple[str, Any], ...] = ()

    def topic(self, template: str, arm: str) -> str:
        """A template resolved as the live node resolves it under ``namespace``."""
        name = template.format(arm=arm)
        return name if name.startswith("/") else f"{self.namespace.rstrip('/')}/{name}"

    def topics(self) -> tuple[list[str], list[str]]:
        """Joint-state and wrench topics of both arms."""
        return [self.topic(self.joint_state_topic, a) for a in self.arms], [
            self.topic(self.wrench_topic, a) for a in self.arms
        ]


def from_parameter_file(path: Path, cell: BagCell | None = None) -> BagCell:
    """``cell`` (default: the simulated one) updated from a ROS 2 parameter file; raises ``CellError``."""
    if not path.is_file():
        raise CellError(f"parameter file not found: {path}")
    if path.stat().st_size > MAX_PARAMS_BYTES:
        raise CellError(f"parameter file {path} is over {MAX_PARAMS_BYTES} bytes")
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as err:
        raise CellError(f"parameter file {path} is not YAML: {str(err).splitlines()[0]}") from err
    from multiscope_estimator.node.estimator_params import declared_defaults  # noqa: PLC0415  (no rclpy)

    known = declared_defaults()
    params: dict[str, Any] = {}
    for key in ("/**", *NODE_SECTIONS):
        section = doc.get(key, {}) if isinstance(doc, dict) else {}
        values = (section or {}).get("ros__parameters", {}) or {}
        if not isinstance(values, dict):
            raise CellError(f"parameter file {path}: section {key} has no ros__parameters mapping")
        unknown = sorted(k for k in values if k not in known)
        if unknown and key != "/**":  # the shared section is every node's; the estimator's own must be its
            raise CellError(f"parameter file {path}: {key} sets parameters multiscope_estimator has not: {unknown}")
        params.update(values)
    out = cell or BagCell()
    arms = (str(params.get("tool_arm", out.arms[0])), str(params.get("probe_arm", out.arms[1])))
    urdfs = tuple(str(params.get(f"{r}_arm_urdf", u)) for r, u in zip(ROLES, out.urdf_files, strict=True))
    bases = tuple(tuple(float(v) for v in params[f"{r}_arm_base"]) for r in ROLES if f"{r}_arm_base" in params)
    return replace(
        out,
        arms=arms,
        joint_state_topic=str(params.get("joint_state_topic", out.joint_state_topic)),
        wrench_topic=str(params.get("wrench_topic", out.wrench_topic)),
        ee_frame=str(params.get("ee_frame", out.ee_frame)),
        base_frame=str(params.get("base_frame", out.base_frame)),
        world_frame=str(params.get("world_frame", out.world_frame)),
        urdf_files=(urdfs[0], urdfs[1]),
        bases=bases if len(bases) == 2 else out.bases,
        estimator=tuple(sorted((k, v) for k, v in params.items() if k in known)),
    )


def static_transform(statics: list[Any], parent: str, child: str) -> Array | None:
    """``parent_T_child`` composed from ``/tf_static`` messages (TFMessage), or None when they do not connect."""
    from panda_sim_bridge.core.kinematics import pose_matrix  # noqa: PLC0415  (the one quaternion -> matrix)

    up = {t.child_frame_id: t for m in statics for t in m.transforms}  # each frame's parent edge (a tree)
    out, frame, seen = np.eye(4), child, set()
    while frame != parent:
        edge = up.get(frame)
        if edge is None or frame in seen:
            return None
        seen.add(frame)
        r, p = edge.transform.rotation, edge.transform.translation
        out = pose_matrix([p.x, p.y, p.z], [r.x, r.y, r.z, r.w]) @ out
        frame = edge.header.frame_id
    return out


def arm_models(cell: BagCell, latched: dict[str, Any], statics: list[Any]) -> tuple[list[str], list[Array]]:
    """Each arm's URDF text and world_T_base (4, 4), resolved as the module docstring says; raises ``CellError``."""
    urdfs, bases = [], []
    for i, (role, arm) in enumerate(zip(ROLES, cell.arms, strict=True)):
        if cell.urdf_files[i]:
            try:
                urdfs.append(Path(cell.urdf_files[i]).read_text(encoding="utf-8"))
            except OSError as err:
                raise CellError(f"cannot read the {role} arm's URDF: {err}") from err
        elif f"/{arm}/robot_description" in latched:
            urdfs.append(str(latched[f"/{arm}/robot_description"].data))
        else:
            raise CellError(f"no URDF of {arm}: give --{role}-arm-urdf (the bag has no /{arm}/robot_description)")
        base_frame = cell.base_frame.format(arm=arm)
        found = static_transform(statics, cell.world_frame, base_frame)
        if found is None and base_frame == cell.world_frame:
            found = np.eye(4)
        if found is None and cell.bases:
            found = base_matrix(cell.bases[i])
        if found is None and f"/{arm}/base_pose" in latched:
            from multiscope_bringup.bag import pose_to_matrix  # noqa: PLC0415

            found = pose_to_matrix(latched[f"/{arm}/base_pose"].pose)
        if found is None:
            raise CellError(
                f"no base pose of {arm}: /tf_static has no {cell.world_frame} -> {base_frame}; give the cell's "
                "parameter file with its *_arm_base"
            )
        bases.append(found)
    return urdfs, bases


def read_cell_topics(reader: Any, by_topic: dict[str, Any], cell: BagCell) -> tuple[dict[str, Any], list[Any]]:
    """The first message of each arm's latched description topics, and every ``/tf_static`` message, of a bag."""
    from multiscope_bringup.bag import first_message  # noqa: PLC0415

    latched = {
        t: first_message(reader, by_topic[t])
        for a in cell.arms
        for t in (f"/{a}/robot_description", f"/{a}/base_pose")
        if t in by_topic
    }
    statics = []
    if "/tf_static" in by_topic:  # (an empty connection list would read every topic)
        conn = by_topic["/tf_static"]
        statics = [reader.deserialize(raw, conn.msgtype) for _, _, raw in reader.messages(connections=[conn])]
    return latched, statics


def spec_from_bag(
    cell: BagCell,
    latched: dict[str, Any],
    statics: list[Any],
    tool: str | None,
    probe: str | None,
    seed: int | None,
) -> EstimatorSpec:
    """The estimator spec of a spec-less bag, built as the live node builds its own (``spec_from_parameters``).

    ``latched`` maps topics to their first message. Each estimator parameter is the file's (``cell.estimator``),
    else the node's default; ``tool``, ``probe`` and ``seed`` where given override the file.
    """
    from multiscope_estimator.node.cell import Cell  # noqa: PLC0415
    from multiscope_estimator.node.estimator_params import declared_defaults, spec_from_parameters  # noqa: PLC0415

    urdfs, bases = arm_models(cell, latched, statics)
    values = {**declared_defaults(), **dict(cell.estimator)}
    values.update({k: v for k, v in (("tool", tool), ("probe", probe), ("seed", seed)) if v is not None})
    node_cell = Cell(
        arms=cell.arms,
        frames=(cell.ee_frame.format(arm=cell.arms[0]), cell.ee_frame.format(arm=cell.arms[1])),
        urdfs=(urdfs[0], urdfs[1]),
        bases=(bases[0], bases[1]),
        base_frames=(cell.base_frame.format(arm=cell.arms[0]), cell.base_frame.format(arm=cell.arms[1])),
        world_frame=cell.world_frame,
        joint_state_topic=cell.joint_state_topic,
        wrench_topic=cell.wrench_topic,
    )
    try:
        return spec_from_parameters(values.__getitem__, node_cell, cell.topic)
    except (TypeError, ValueError) as err:
        raise CellError(f"an estimator parameter of the file is malformed: {err}") from err
