"""Poke detection from two arms' wrench streams: onset and release with hysteresis, zeroing from the static window.

Both arms' samples arrive paired (same stamp, see the node). While no contact is active, the last
``static_window_s`` of samples (minus a short guard just before the current one) is the static window: its mean is
the bias to subtract and its covariance is Sigma_m (paper Sec. IV-B). The detector is armed only while that window
is static (force standard deviation below ``max_static_std`` and EE displacement below ``motion_tolerance`` on both
arms), so inertial loads of a moving arm do not count as contact; a "contact" during which an EE moves more than
``motion_tolerance`` is discarded (the bias of a static window holds only for that pose: the held object's weight
turns with the EE), except that a contact which stayed still for ``min_contact_s`` and then moves ends
``guard_s`` before the motion (a retract that starts before the force fell below release). Contact starts when
either arm's zeroed force exceeds ``onset_force`` and ends when both fall below ``release_force``. The reported
wrench is the mean zeroed wrench over the contact, without its first ``transient_fraction``. A contact with a gap
of more than ``max_gap_s`` between samples (an arm went silent) is discarded as ``input_gap_during_contact``.

Cost at 1 kHz: the static window's statistics (mean, covariance, stillness) are recomputed at most every
``refresh_s`` of stamps; between refreshes a sample is compared with the last bias, and a sample that crosses the
onset threshold triggers a fresh computation before contact is declared, so the decision is the same.
Wrenches here are in the core's convention (environment on object); convert libfranka readings with
``sensor.from_franka`` first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.sensor import fit_static_window

Array = NDArray[np.float64]


@dataclass(frozen=True)
class DetectorConfig:
    """Thresholds (N), windows (s) and limits of the poke detector."""

    onset_force: float = 0.6
    release_force: float = 0.3
    static_window_s: float = 0.3
    guard_s: float = 0.02
    min_static_samples: int = 10
    max_static_std: float = 0.15
    motion_tolerance: float = 5e-4
    min_contact_s: float = 0.05
    max_contact_s: float = 10.0
    transient_fraction: float = 0.2
    max_gap_s: float = 0.1
    refresh_s: float = 0.01

    def __post_init__(self) -> None:
        if not 0 < self.release_force < self.onset_force:
            raise ValueError("need 0 < release_force < onset_force")
        if self.max_static_std <= 0 or self.motion_tolerance <= 0:
            raise ValueError("max_static_std and motion_tolerance must be > 0")
        if self.static_window_s <= self.guard_s or self.min_static_samples < 2 or self.min_contact_s < 0:
            raise ValueError("static window must exceed the guard, min_static_samples >= 2, min_contact_s >= 0")
        if self.max_contact_s <= self.min_contact_s or not 0 <= self.transient_fraction < 1:
            raise ValueError("max_contact_s must exceed min_contact_s and transient_fraction be in [0, 1)")
        if self.max_gap_s <= 0 or not 0 <= self.refresh_s < self.static_window_s:
            raise ValueError("max_gap_s must be > 0 and refresh_s in [0, static_window_s)")


@dataclass(frozen=True)
class DetectedPoke:
    """A finished poke: the estimator's ``Poke`` plus the contact interval (ns) and sample counts."""

    poke: Poke
    start_ns: int
    end_ns: int
    contact_samples: int
    static_samples: int


def _peak_force(zeroed: Array) -> float:
    """The larger of the two arms' force magnitudes in a (12,) zeroed sample (``np.linalg.norm``'s very sum)."""
    f0, f1 = zeroed[0:3], zeroed[6:9]
    return max(math.sqrt(f0 @ f0), math.sqrt(f1 @ f1))


class _Window:
    """The static window's samples, oldest first, in preallocated arrays: ``_refresh`` reads a slice of them.

    Written by hand (no ring buffer of numpy rows in the libraries at hand hands out contiguous slices): the window
    was a deque of tuples that every refresh copied into a new array, the largest cost of the detector at 1 kHz.
    A slice of a C-contiguous array has the layout of that copy, so the statistics are bit for bit the same.
    """

    def __init__(self, capacity: int = 1024) -> None:
        self.t = np.zeros(capacity, dtype=np.int64)
        self.x = np.zeros((capacity, 12))  # both arms' wrenches
        self.e = np.zeros((capacity, 6))  # both arms' EE positions
        self.lo = self.hi = 0

    def append(self, stamp_ns: int, x: Array, e: Array) -> None:
        if self.hi == len(self.t):  # at the end: move the live samples to the front, growing if they fill it
            n = self.hi - self.lo
            if 2 * n > len(self.t):
                self.t = np.concatenate((self.t, self.t))
                self.x = np.concatenate((self.x, self.x))
                self.e = np.concatenate((self.e, self.e))
            for a in (self.t, self.x, self.e):
                a[:n] = a[self.lo : self.hi].copy()
            self.lo, self.hi = 0, n
        self.t[self.hi], self.x[self.hi], self.e[self.hi] = stamp_ns, x, e
        self.hi += 1

    def drop_older(self, stamp_ns: int, age_ns: float) -> None:
        """Forget the samples more than ``age_ns`` older than ``stamp_ns``."""
        while self.lo < self.hi and stamp_ns - int(self.t[self.lo]) > age_ns:
            self.lo += 1

    def clear(self) -> None:
        self.lo = self.hi = 0


class PokeDetector:
    """Stateful onset/release detector over paired samples (see the module docstring)."""

    def __init__(self, config: DetectorConfig) -> None:
        self.config = config
        self._static = _Window()  # stamps, wrenches (12,), EE positions (6,)
        self._contact: list[tuple[int, Array, Array]] = []
        self._bias: Array | None = None
        self._cov: Array | None = None
        self._static_count = 0
        self._armed_at: int | None = None  # stamp of the last static-window refresh
        self._armed_bias: Array | None = None  # its bias and Sigma_m; None while not static
        self._armed_cov: Array | None = None
        self._armed_count = 0
        self.rejected: dict[str, int] = {}

    @property
    def in_contact(self) -> bool:
        """True between an onset and its release."""
        return bool(self._contact)

    def reset(self) -> None:
        """Forget all state (a new estimation, or input streams that restarted)."""
        self._end_contact()
        self._bias = self._cov = None

    def _end_contact(self) -> None:
        self._contact = []
        self._static.clear()
        self._armed_at = None
        self._armed_bias = self._armed_cov = None

    def _refresh(self, stamp_ns: int, ee_pos: Array) -> None:
        """Recompute the static window's bias and Sigma_m, or disarm when it is not static."""
        cfg = self.config
        self._armed_at = stamp_ns
        self._armed_bias = self._armed_cov = None
        win = self._static
        stamps = win.t[win.lo : win.hi]  # increasing: the samples past the guard are the first ones
        n = int(np.count_nonzero(stamp_ns - stamps >= cfg.guard_s * 1e9))
        if n < cfg.min_static_samples:
            return
        arr = win.x[win.lo : win.lo + n]
        pos = np.concatenate((win.e[win.lo : win.lo + n], ee_pos[None])).reshape(-1, 2, 3)
        moving = np.linalg.norm(pos - pos[0], axis=2).max() > cfg.motion_tolerance
        if moving or max(arr[:, 0:3].std(axis=0).max(), arr[:, 6:9].std(axis=0).max()) > cfg.max_static_std:
            return  # an arm is moving: not armed
        self._armed_bias = arr.mean(axis=0)
        self._armed_cov = np.stack([fit_static_window(arr[:, :6]).covariance, fit_static_window(arr[:, 6:]).covariance])
        self._armed_count = len(arr)

    def _reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def feed(self, stamp_ns: int, wrenches: Array, w_T_ee: Array) -> DetectedPoke | None:
        """Add one paired sample: ``wrenches`` (2, 6) core convention, ``w_T_ee`` (2, 4, 4); returns a finished poke."""
        cfg = self.config
        w = np.asarray(wrenches, dtype=np.float64).reshape(12)
        poses = np.asarray(w_T_ee, dtype=np.float64)
        ee_pos = poses[:, :3, 3].reshape(6)
        if not self._contact:
            self._static.append(stamp_ns, w, ee_pos)
            self._static.drop_older(stamp_ns, cfg.static_window_s * 1e9)
            stale = self._armed_at is None or stamp_ns - self._armed_at >= cfg.refresh_s * 1e9
            if stale:
                self._refresh(stamp_ns, ee_pos)
            if self._armed_bias is None:
                return None
            zeroed = w - self._armed_bias
            if _peak_force(zeroed) <= cfg.onset_force:
                return None
            if not stale:  # decide onset on fresh statistics
                self._refresh(stamp_ns, ee_pos)
                if self._armed_bias is None:
                    return None
                zeroed = w - self._armed_bias
                if _peak_force(zeroed) <= cfg.onset_force:
                    return None
            self._bias = self._armed_bias
            self._cov = self._armed_cov
            self._static_count = self._armed_count
            self._contact = [(stamp_ns, zeroed, poses)]
            return None
        assert self._bias is not None
        assert self._cov is not None
        zeroed = w - self._bias
        if stamp_ns - self._contact[-1][0] > cfg.max_gap_s * 1e9:
            self._reject("input_gap_during_contact")
            self._end_contact()
            return None
        onset_pos = self._contact[0][2][:, :3, 3]
        if np.linalg.norm(poses[:, :3, 3] - onset_pos, axis=1).max() > cfg.motion_tolerance:
            # an arm moved: the contact ends ``guard_s`` before this sample (a retract that starts before the
            # force has fallen below release; a Franka's estimate jumps as soon as a joint moves); what was still
            # before that is a poke if it lasted ``min_contact_s``
            still = [c for c in self._contact if stamp_ns - c[0] >= cfg.guard_s * 1e9]
            self._end_contact()
            if len(still) < 2 or still[-1][0] - still[0][0] < cfg.min_contact_s * 1e9:
                self._reject("moved_during_contact")
                return None
            return self._finish(still)
        self._contact.append((stamp_ns, zeroed, poses))
        duration = stamp_ns - self._contact[0][0]
        if duration > cfg.max_contact_s * 1e9:
            self._reject("contact_never_released")
            self._end_contact()
            return None
        if _peak_force(zeroed) >= cfg.release_force:
            return None
        contact = self._contact[:-1]  # the release sample is already below threshold
        self._end_contact()
        if duration < cfg.min_contact_s * 1e9 or len(contact) < 2:
            self._reject("contact_too_short")
            return None
        return self._finish(contact)

    def _finish(self, contact: list[tuple[int, Array, Array]]) -> DetectedPoke:
        """The poke of a finished contact's samples (stamp, zeroed wrench, poses), its transient dropped."""
        cfg = self.config
        assert self._cov is not None
        steady = contact[int(len(contact) * cfg.transient_fraction) :]
        mean = np.mean([z for _, z, _ in steady], axis=0).reshape(2, 6)
        poses = steady[len(steady) // 2][2]
        poke = Poke(w_T_ee=poses, wrench_ee=mean, wrench_cov=self._cov, stamp_ns=contact[-1][0])
        return DetectedPoke(poke, contact[0][0], contact[-1][0], len(contact), self._static_count)
