"""The batch reader of JointState and WrenchStamped payloads against rosbags' own serializer and decoder."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from multiscope_estimator.node.boundary import stamp_ns  # the message path's stamp: the batch must equal it
from multiscope_estimator.node.cdr import BatchReader, joint_state_layout, wrench_stamped_layout

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
JS, WS = "sensor_msgs/msg/JointState", "geometry_msgs/msg/WrenchStamped"


def _header(k: int, frame: str) -> Any:
    stamp = T["builtin_interfaces/msg/Time"](sec=1_700_000_000 + k, nanosec=(k * 123_456_789) % 1_000_000_000)
    return T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)


def joint_state(k: int, names: list[str], frame: str = "", velocity: bool = True, effort: bool = True) -> bytes:
    rng = np.random.default_rng(k)
    n = len(names)
    msg = T[JS](
        header=_header(k, frame),
        name=names,
        position=rng.normal(size=n),
        velocity=rng.normal(size=n) if velocity else np.zeros(0),
        effort=rng.normal(size=n) if effort else np.zeros(0),
    )
    return bytes(STORE.serialize_cdr(msg, JS))


def wrench(k: int, frame: str) -> bytes:
    f, t = np.random.default_rng(k).normal(size=(2, 3))
    vec = T["geometry_msgs/msg/Vector3"]
    w = T["geometry_msgs/msg/Wrench"](force=vec(*f), torque=vec(*t))
    return bytes(STORE.serialize_cdr(T[WS](header=_header(k, frame), wrench=w), WS))


def _values(msg: Any) -> np.ndarray:
    if msg.__msgtype__ == JS:
        return np.asarray(msg.position, dtype=np.float64)
    f, t = msg.wrench.force, msg.wrench.torque
    return np.array([f.x, f.y, f.z, t.x, t.y, t.z])


def _assert_as_rosbags(reader: BatchReader, payloads: list[bytes], typename: str) -> None:
    batch = reader.read(payloads)
    assert batch is not None and batch.indices == list(range(len(payloads)))
    for k, data in enumerate(payloads):
        msg = STORE.deserialize_cdr(data, typename)
        assert batch.stamps_ns[k] == stamp_ns(msg)
        assert batch.values[k].tobytes() == _values(msg).tobytes()  # bit for bit
        assert batch.layout.frame_id == msg.header.frame_id
        if typename == JS:
            assert list(batch.layout.names) == list(msg.name)


NAMES = [[], ["j"], ["joint_1", "joint_22"], [f"panda_1_joint{i}" for i in range(1, 8)], ["a" * n for n in range(9)]]


@pytest.mark.parametrize("names", NAMES)
@pytest.mark.parametrize("frame", ["", "a", "abc", "panda_1_link8"])
@pytest.mark.parametrize("arrays", [(True, True), (False, False), (True, False)])
def test_joint_states_read_as_rosbags_decodes_them(names: list[str], frame: str, arrays: tuple[bool, bool]) -> None:
    """Every name and frame length (alignment), empty and full velocity/effort: stamps and positions as rosbags."""
    payloads = [joint_state(k, names, frame, *arrays) for k in range(5)]
    _assert_as_rosbags(BatchReader(joint_state_layout), payloads, JS)


@pytest.mark.parametrize("frame", ["", "a", "ab", "abc", "abcd", "panda_2_link8", "x" * 12])
def test_wrenches_read_as_rosbags_decodes_them(frame: str) -> None:
    _assert_as_rosbags(BatchReader(wrench_stamped_layout), [wrench(k, frame) for k in range(5)], WS)


def test_payloads_of_another_layout_are_left_to_the_caller() -> None:
    """A batch mixing two layouts reads those of the first payload's; the next batch may start with the other."""
    a = [f"panda_1_joint{i}" for i in range(1, 8)]
    b = [*reversed(a), "extra"]
    payloads = [joint_state(k, a if k % 3 else b) for k in range(9)]
    reader = BatchReader(joint_state_layout)
    first = reader.read(payloads)
    assert first is not None and first.indices == [0, 3, 6] and list(first.layout.names) == b
    second = reader.read(payloads[1:])
    assert second is not None and second.indices == [0, 1, 3, 4, 6, 7] and list(second.layout.names) == a
    frames = [wrench(k, "f1" if k % 2 else "frame_2") for k in range(4)]
    got = BatchReader(wrench_stamped_layout).read(frames)
    assert got is not None and got.indices == [0, 2] and got.layout.frame_id == "frame_2"


def test_a_torn_or_foreign_payload_is_not_read() -> None:
    """Cut anywhere, big-endian, or with junk past the alignment padding: left to rosbags (which refuses it too)."""
    good = joint_state(1, [f"panda_1_joint{i}" for i in range(1, 8)], "base")
    reader = BatchReader(joint_state_layout)
    for cut in range(len(good) - 3):  # rosbags accepts a payload short of at most 3 bytes of padding
        torn = good[:cut]
        with pytest.raises(Exception):  # noqa: B017  (the independent answer: rosbags cannot decode it)
            STORE.deserialize_cdr(torn, JS)
        got = reader.read([good, torn])
        assert got is not None and got.indices == [0]
        assert reader.read([torn]) is None
    assert reader.read([b"\x00\x00" + good[2:]]) is None  # big-endian encapsulation
    assert reader.read([good + bytes(8)]) is None  # more than padding after the message
    w = wrench(1, "frame")
    assert BatchReader(wrench_stamped_layout).read([w[:-1]]) is None


def test_corrupted_bytes_are_read_only_as_rosbags_decodes_them() -> None:
    """Random byte flips anywhere: what the reader reads, rosbags decodes to the same stamp, names and values."""
    rng = np.random.default_rng(7)
    good = joint_state(2, [f"panda_2_joint{i}" for i in range(1, 8)], "base")
    read = 0
    for _ in range(2000):
        data = bytearray(good)
        for at in rng.integers(0, len(data), size=int(rng.integers(1, 4))):
            data[at] = int(rng.integers(0, 256))
        payload = bytes(data)
        batch = BatchReader(joint_state_layout).read([payload])
        if batch is None:
            continue
        read += 1
        layout = batch.layout
        trailing = layout.size - layout.shared[-1][0]
        try:
            msg = STORE.deserialize_cdr(payload, JS)
        except Exception:  # rosbags allows 3 bytes of padding after a message, Fast-CDR pads up to 7
            assert 3 < trailing <= 7
            msg = STORE.deserialize_cdr(payload[: layout.shared[-1][0]], JS)
        assert batch.stamps_ns[0] == stamp_ns(msg)
        assert list(layout.names) == list(msg.name) and layout.frame_id == msg.header.frame_id
        assert batch.values[0].tobytes() == np.asarray(msg.position).tobytes()
    assert read > 1000  # most flips land in values, stamps and padding: still read
