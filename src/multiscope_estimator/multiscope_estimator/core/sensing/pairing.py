"""Time pairing of the two arms' streams: joint states and wrenches matched by stamp within a tolerance.

Each arm publishes joint states and wrenches with its own stamps (the drivers' measurement times). A paired sample
is emitted for every tool-arm wrench once the probe arm's wrench and both arms' joint states nearest to its stamp are
known within ``tolerance_ns``; wrenches that cannot be paired are counted as rejected, never silently dropped.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PairedSample:
    """Both arms at one instant: stamp (ns, the tool wrench's), joint positions, wrenches (libfranka sign)."""

    stamp_ns: int
    q: tuple[Array, Array]
    wrench_franka: tuple[Array, Array]


class _Stream:
    """A bounded, stamp-sorted buffer of one input."""

    def __init__(self, maxlen: int) -> None:
        self.stamps: deque[int] = deque(maxlen=maxlen)
        self.values: deque[Array] = deque(maxlen=maxlen)

    def add(self, stamp_ns: int, value: Array) -> bool:
        if self.stamps and stamp_ns <= self.stamps[-1]:
            return False  # stamps must increase: repeated or backwards samples are rejected
        self.stamps.append(stamp_ns)
        self.values.append(value)
        return True

    def nearest(self, stamp_ns: int) -> tuple[int, Array] | None:
        """The sample nearest to ``stamp_ns`` (the earlier one of two equally near)."""
        stamps = self.stamps
        i = len(stamps)
        if not i:
            return None
        # stamps increase and queries are near the newest sample: walk back from the end instead of copying the
        # whole buffer on every call (this runs for every 1 kHz sample)
        while i > 0 and stamps[i - 1] >= stamp_ns:
            i -= 1
        if i == len(stamps) or (i > 0 and stamp_ns - stamps[i - 1] <= stamps[i] - stamp_ns):
            i -= 1
        return stamps[i], self.values[i]

    @property
    def latest(self) -> int | None:
        return self.stamps[-1] if self.stamps else None


class StreamPairer:
    """Pairs 4 streams (joint states and wrenches of arms 0 and 1) into ``PairedSample``s."""

    STREAMS = ("js0", "js1", "w0", "w1")

    def __init__(self, tolerance_ns: int = 5_000_000, buffer: int = 2000) -> None:
        if tolerance_ns <= 0 or buffer < 10:
            raise ValueError("pairing tolerance must be > 0 and buffer >= 10")
        self.tolerance_ns = tolerance_ns
        self._streams = {name: _Stream(buffer) for name in self.STREAMS}
        self._others = [self._streams[s] for s in ("js0", "js1", "w1")]  # the partners of a tool-arm wrench
        self._pending: deque[tuple[int, Array]] = deque()
        self.rejected: dict[str, int] = {}

    def _reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def add(self, stream: str, stamp_ns: int, value: Array) -> list[PairedSample]:
        """Add one sample to ``stream`` (one of ``STREAMS``); returns the samples that became complete."""
        if not self._streams[stream].add(stamp_ns, value):
            self._reject(f"{stream}_stamp_not_increasing")
            return []
        if stream == "w0":
            self._pending.append((stamp_ns, value))
        return self._flush()

    def _flush(self) -> list[PairedSample]:
        out: list[PairedSample] = []
        others = self._others
        while self._pending:
            t, w0 = self._pending[0]
            latest = [s.latest for s in others]
            known = [x for x in latest if x is not None]
            if len(known) < len(latest) or min(known) < t:
                # a partner may still arrive; give up once the newest data is far past t (a silent stream)
                newest = max(known, default=None)
                if newest is not None and newest - t > 20 * self.tolerance_ns:
                    self._pending.popleft()
                    self._reject("unpaired_wrench")
                    continue
                break
            self._pending.popleft()
            near = [s.nearest(t) for s in others]
            if any(n is None or abs(n[0] - t) > self.tolerance_ns for n in near):
                self._reject("no_partner_within_tolerance")
                continue
            js0, js1, w1 = (n[1] for n in near if n is not None)
            out.append(PairedSample(t, (js0, js1), (w0, w1)))
        return out

    def latest(self, stream: str) -> int | None:
        """The newest accepted stamp of ``stream`` (ns), None when empty."""
        return self._streams[stream].latest

    def clear(self) -> None:
        """Forget everything buffered."""
        for s in self._streams.values():
            s.stamps.clear()
            s.values.clear()
        self._pending.clear()
