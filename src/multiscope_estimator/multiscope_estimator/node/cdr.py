"""Batches of the two 1 kHz inputs' CDR payloads (JointState, WrenchStamped) read into numpy arrays at once.

Written by hand because no decoder at hand reads a batch: rosbags and rclpy decode one message per call, into
message objects, and at 2 arms x 2 topics x 1 kHz the per-message cost was the largest part of the estimator's main
thread (``benchmark load``). A driver sends every message of a topic with one layout: the same frame id, the same
joint names, the same sequence lengths, so the same byte length. ``BatchReader`` parses the first payload's layout
once (checking each string and count as rosbags does), then reads every payload of that layout in the batch with
one numpy view: the stamps and the float64 values the estimator uses (joint positions; the six wrench components).

Only payloads whose layout bytes (encapsulation, frame id, names, sequence counts) equal the parsed one's and whose
length is the same are read here; the rest are left to the caller (``misfits``), which decodes them one by one as
before, so a torn, big-endian or odd payload still meets rosbags, rclpy and the boundary's checks and counters.
The values are the payload's own bytes, so what the estimator is fed is bit for bit what a decoded message holds.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

_U32 = struct.Struct("<I").unpack_from
_CDR_LE = b"\x00\x01"  # the encapsulation id of little-endian plain CDR
_MAX_SEQUENCE = 4096  # far above any arm's joint count; a larger count is not a layout this reader handles
_HEADER_END = 12  # encapsulation (4 bytes), then the stamp: sec int32, nanosec uint32


@dataclass(frozen=True)
class Layout:
    """One payload layout: its byte length, the byte ranges every payload of it shares, where its floats are."""

    size: int
    shared: tuple[tuple[int, int], ...]  # (start, end) byte ranges that must equal the parsed payload's
    values_at: int  # byte offset of the float64s read
    n_values: int
    frame_id: str
    names: tuple[str, ...]  # joint names (JointState); empty for a wrench


@dataclass(frozen=True)
class Batch:
    """The payloads of one batch that fit ``layout``: their indices, stamps (int ns) and values (n, n_values)."""

    layout: Layout
    indices: list[int]
    stamps_ns: list[int]
    values: NDArray[np.float64]


class _UnhandledError(Exception):
    """The payload is not one this reader handles (the caller decodes it one by one)."""


def _string(data: bytes, pos: int) -> tuple[str, int]:
    """The CDR string at ``pos`` (4-aligned): its text and the position after its terminating NUL."""
    n = _U32(data, pos)[0]
    end = pos + 4 + n
    if n < 1 or end > len(data) or data[end - 1] != 0:
        raise _UnhandledError
    return data[pos + 4 : end - 1].decode(), end


def _align(pos: int, k: int) -> int:
    """``pos`` (absolute; CDR aligns relative to the body, which starts at byte 4) aligned to ``k``."""
    return 4 + ((pos - 4 + k - 1) & -k)


def _count(data: bytes, pos: int) -> tuple[int, int]:
    """A sequence count at ``pos`` (4-aligned) and the position after it."""
    n = _U32(data, pos)[0]
    if n > _MAX_SEQUENCE:
        raise _UnhandledError
    return n, pos + 4


def _check_end(data: bytes, end: int) -> None:
    if end > len(data) or len(data) - end > 7:  # alignment padding at most (rosbags allows 3, Fast-CDR pads to 8)
        raise _UnhandledError


def _header(data: bytes) -> tuple[str, int]:
    if len(data) < _HEADER_END + 4 or data[:2] != _CDR_LE:
        raise _UnhandledError
    return _string(data, _HEADER_END)


def joint_state_layout(data: bytes) -> Layout:
    """The layout of a ``sensor_msgs/msg/JointState`` payload; reads position, shares the rest but the arrays."""
    frame_id, pos = _header(data)
    n_names, pos = _count(data, _align(pos, 4))
    names = []
    for _ in range(n_names):
        name, pos = _string(data, _align(pos, 4))
        names.append(name)
    shared = []
    start = _HEADER_END
    arrays = []
    for _ in range(3):  # position, velocity, effort: a count, then float64s 8-aligned
        n, pos = _count(data, _align(pos, 4))
        if n:
            pos = _align(pos, 8)
        shared.append((start, pos))  # everything since the last array: strings, counts, padding
        arrays.append((pos, n))
        pos += 8 * n
        start = pos
    _check_end(data, pos)
    shared.append((pos, len(data)))
    return Layout(len(data), ((0, 2), *shared), arrays[0][0], arrays[0][1], frame_id, tuple(names))


def wrench_stamped_layout(data: bytes) -> Layout:
    """The layout of a ``geometry_msgs/msg/WrenchStamped`` payload: its six float64s, force then torque."""
    frame_id, pos = _header(data)
    at = _align(pos, 8)
    _check_end(data, at + 48)
    return Layout(len(data), ((0, 2), (_HEADER_END, at), (at + 48, len(data))), at, 6, frame_id, ())


class BatchReader:
    """Reads the payloads of one topic that share the layout ``parse`` finds (see the module docstring)."""

    def __init__(self, parse: Callable[[bytes], Layout]) -> None:
        self._parse = parse
        self._layout: Layout | None = None
        self._key: bytes = b""  # the shared bytes of the layout, concatenated

    def _fits(self, data: bytes) -> bool:
        layout = self._layout
        return (
            layout is not None
            and len(data) == layout.size
            and b"".join(data[a:b] for a, b in layout.shared) == self._key
        )

    def read(self, payloads: list[bytes]) -> Batch | None:
        """The payloads of the batch that fit the layout (the last one's, or the first payload's); None if none do."""
        if not payloads:
            return None
        layout = self._layout
        if layout is None or not self._fits(payloads[0]):
            try:
                layout = self._parse(payloads[0])
            except (_UnhandledError, struct.error, UnicodeDecodeError):
                return None
            self._layout = layout
            self._key = b"".join(payloads[0][a:b] for a, b in layout.shared)
        indices = [i for i, d in enumerate(payloads) if self._fits(d)]
        rows = np.frombuffer(b"".join(payloads[i] for i in indices), dtype=np.uint8).reshape(len(indices), -1)
        stamp = np.ascontiguousarray(rows[:, 4:_HEADER_END]).view("<u4")
        sec = stamp[:, 0].view("<i4").astype(np.int64)
        stamps = (sec * 1_000_000_000 + stamp[:, 1]).tolist()
        at = layout.values_at
        values = np.ascontiguousarray(rows[:, at : at + 8 * layout.n_values]).view("<f8").astype(np.float64, copy=False)
        return Batch(layout, indices, stamps, values)
