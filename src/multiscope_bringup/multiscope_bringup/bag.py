"""MCAP recording in rosbag2 layout (metadata.yaml version 9) through rosbags, and numpy -> message builders.

Used by the ROS-free pipeline (``multiscope demo``), which serialises its own messages; the live recorder node
writes raw DDS payloads instead. Our interface types are registered from the ``.msg`` files of ``multiscope_msgs``,
so bags carry their definitions and decode anywhere (rosbags, Foxglove, ``mcap``) without this workspace.
"""

from __future__ import annotations

from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

Array = NDArray[np.float64]
_ZERO = QosTime(0, 0)


class BagError(RuntimeError):
    """A bag cannot be used: missing, unreadable, or without a required topic."""


def first_message(reader: Any, conn: Any) -> Any:
    """The first message of a connection (latched topics hold one)."""
    for _, _, raw in reader.messages(connections=[conn]):
        return reader.deserialize(raw, conn.msgtype)
    raise BagError(f"topic {conn.topic} has no message")


def qos(depth: int, reliable: bool, latched: bool, keep_all: bool = False) -> Qos:
    """A rosbags QoS record (the form rosbag2 writes into metadata.yaml v9)."""
    return Qos(
        QosHistory.KEEP_ALL if keep_all else QosHistory.KEEP_LAST,
        depth,
        QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
        _ZERO,
        _ZERO,
        QosLiveliness.AUTOMATIC,
        _ZERO,
        False,
    )


def pose_to_matrix(pose: Any) -> Array:
    """(4, 4) matrix of a geometry_msgs/Pose (any message object with ``position`` and ``orientation``)."""
    from panda_sim_bridge.core.kinematics import pose_matrix  # noqa: PLC0415  (the one quaternion -> matrix)

    p, q = pose.position, pose.orientation
    return pose_matrix([p.x, p.y, p.z], [q.x, q.y, q.z, q.w])


SENSOR_QOS = qos(100, reliable=False, latched=False)
LATCHED_QOS = qos(1, reliable=True, latched=True)
RELIABLE_QOS = qos(10, reliable=True, latched=False)


def msg_dir() -> Path:
    """Directory of multiscope_msgs' ``.msg`` files (installed share dir, else the source tree)."""
    try:
        from ament_index_python.packages import get_package_share_directory  # noqa: PLC0415

        installed = Path(get_package_share_directory("multiscope_msgs")) / "msg"
        if installed.is_dir():
            return installed
    except (ImportError, LookupError):
        pass
    return Path(__file__).resolve().parents[2] / "multiscope_msgs" / "msg"


def typestore() -> Any:
    """The ROS 2 Jazzy typestore with ``multiscope_msgs`` registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict[str, Any] = {}
    for path in sorted(msg_dir().glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(encoding="utf-8"), f"multiscope_msgs/msg/{path.stem}"))
    store.register(types)
    return store


class BagRecorder:
    """Write messages to a new rosbag2 MCAP directory; refuses to overwrite. Use as a context manager."""

    def __init__(self, path: Path, store: Any | None = None) -> None:
        if path.exists():
            raise FileExistsError(f"bag path exists: {path}")
        self.path = path
        self.store = store or typestore()
        self._writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._connections: dict[str, Any] = {}
        self.counts: dict[str, int] = {}

    def __enter__(self) -> BagRecorder:
        self._writer.open()
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self._writer.close()

    def write(self, topic: str, msg: Any, t_ns: int, qos: Qos = SENSOR_QOS) -> None:
        """Serialise ``msg`` (a typestore message) and write it at log time ``t_ns``."""
        msgtype = msg.__msgtype__
        conn = self._connections.get(topic)
        if conn is None:
            conn = self._writer.add_connection(topic, msgtype, typestore=self.store, offered_qos_profiles=[qos])
            self._connections[topic] = conn
        self._writer.write(conn, t_ns, self.store.serialize_cdr(msg, msgtype))
        self.counts[topic] = self.counts.get(topic, 0) + 1


class Messages:
    """Builders of typestore messages from numpy values (SI units; frames given by the caller)."""

    def __init__(self, store: Any) -> None:
        self.t = store.types

    def time(self, t_ns: int) -> Any:
        """builtin_interfaces/Time of int ns."""
        return self.t["builtin_interfaces/msg/Time"](sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)

    def header(self, t_ns: int, frame_id: str) -> Any:
        """std_msgs/Header."""
        return self.t["std_msgs/msg/Header"](stamp=self.time(t_ns), frame_id=frame_id)

    def clock(self, t_ns: int) -> Any:
        """rosgraph_msgs/Clock."""
        return self.t["rosgraph_msgs/msg/Clock"](clock=self.time(t_ns))

    def joint_state(self, t_ns: int, names: list[str], q: Array, dq: Array, tau: Array) -> Any:
        """sensor_msgs/JointState (rad, rad/s, N m)."""
        return self.t["sensor_msgs/msg/JointState"](
            header=self.header(t_ns, ""),
            name=names,
            position=np.asarray(q, dtype=np.float64),
            velocity=np.asarray(dq, dtype=np.float64),
            effort=np.asarray(tau, dtype=np.float64),
        )

    def wrench_stamped(self, t_ns: int, frame_id: str, w: Array) -> Any:
        """geometry_msgs/WrenchStamped of [F (N); T (N m)]."""
        v3 = self.t["geometry_msgs/msg/Vector3"]
        wrench = self.t["geometry_msgs/msg/Wrench"](
            force=v3(x=float(w[0]), y=float(w[1]), z=float(w[2])),
            torque=v3(x=float(w[3]), y=float(w[4]), z=float(w[5])),
        )
        return self.t["geometry_msgs/msg/WrenchStamped"](header=self.header(t_ns, frame_id), wrench=wrench)

    def wrench(self, w: Array) -> Any:
        """geometry_msgs/Wrench of [F (N); T (N m)]."""
        return self.wrench_stamped(0, "", w).wrench

    def string(self, text: str) -> Any:
        """std_msgs/String."""
        return self.t["std_msgs/msg/String"](data=text)

    def pose_stamped(self, t_ns: int, frame_id: str, matrix: Array) -> Any:
        """geometry_msgs/PoseStamped of a (4, 4) pose."""
        from scipy.spatial.transform import Rotation  # noqa: PLC0415

        q = Rotation.from_matrix(matrix[:3, :3]).as_quat()
        x, y, z = (float(v) for v in matrix[:3, 3])
        pose = self.t["geometry_msgs/msg/Pose"](
            position=self.t["geometry_msgs/msg/Point"](x=x, y=y, z=z),
            orientation=self.t["geometry_msgs/msg/Quaternion"](
                x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])
            ),
        )
        return self.t["geometry_msgs/msg/PoseStamped"](header=self.header(t_ns, frame_id), pose=pose)

    def pose_se2(self, pose: Array) -> Any:
        """geometry_msgs/Pose of an in-hand pose (x, z, theta about y)."""
        x, z, th = (float(v) for v in pose)
        point = self.t["geometry_msgs/msg/Point"](x=x, y=0.0, z=z)
        quat = self.t["geometry_msgs/msg/Quaternion"](x=0.0, y=float(np.sin(th / 2)), z=0.0, w=float(np.cos(th / 2)))
        return self.t["geometry_msgs/msg/Pose"](position=point, orientation=quat)

    def pose_stamped_se2(self, t_ns: int, frame_id: str, pose: Array) -> Any:
        """geometry_msgs/PoseStamped of an in-hand pose."""
        return self.t["geometry_msgs/msg/PoseStamped"](header=self.header(t_ns, frame_id), pose=self.pose_se2(pose))

    def pose_with_covariance(self, t_ns: int, frame_id: str, pose: Array, cov_xz_theta: Array) -> Any:
        """geometry_msgs/PoseWithCovarianceStamped; the 3x3 (x, z, theta) covariance goes to (x, z, rotY) of the 6x6."""
        cov = np.zeros((6, 6))
        idx = [0, 2, 4]  # x, z, rotation about y in REP 103 order (x, y, z, rotX, rotY, rotZ)
        cov[np.ix_(idx, idx)] = cov_xz_theta
        cov[1, 1] = cov[3, 3] = cov[5, 5] = 1e-9  # constrained by the grasp; never report exactly 0
        pwc = self.t["geometry_msgs/msg/PoseWithCovariance"](pose=self.pose_se2(pose), covariance=cov.reshape(36))
        return self.t["geometry_msgs/msg/PoseWithCovarianceStamped"](header=self.header(t_ns, frame_id), pose=pwc)

    def particle_cloud(self, t_ns: int, frame_id: str, object_id: str, poses: Array, weights: Array) -> Any:
        """multiscope_msgs/ParticleCloud."""
        particle = self.t["multiscope_msgs/msg/Particle"]
        parts = [particle(pose=self.pose_se2(p), weight=float(w)) for p, w in zip(poses, weights, strict=True)]
        return self.t["multiscope_msgs/msg/ParticleCloud"](
            header=self.header(t_ns, frame_id), object_id=object_id, particles=parts
        )

    def poke_event(
        self, t_ns: int, index: int, start_ns: int, end_ns: int, frames: tuple[str, str], wrenches: Array, covs: Array
    ) -> Any:
        """multiscope_msgs/PokeEvent (wrenches in libfranka sign as published, covariances row-major)."""
        return self.t["multiscope_msgs/msg/PokeEvent"](
            header=self.header(t_ns, ""),
            index=index,
            start=self.time(start_ns),
            end=self.time(end_ns),
            tool_frame_id=frames[0],
            probe_frame_id=frames[1],
            tool_wrench=self.wrench(wrenches[0]),
            probe_wrench=self.wrench(wrenches[1]),
            tool_wrench_covariance=np.asarray(covs[0]).reshape(36),
            probe_wrench_covariance=np.asarray(covs[1]).reshape(36),
        )
