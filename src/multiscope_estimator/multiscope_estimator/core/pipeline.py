"""The estimation pipeline shared by the live node and offline bag estimation (one code path, bit-identical).

Inputs per arm: joint positions (in the URDF's joint order) and libfranka-convention wrenches, each with its
measurement stamp. Pairing -> forward kinematics -> zeroing and poke detection -> MultiSCOPE update. The update can be
run inline (offline) or handed to a worker by the caller (live): ``feed_*`` returns detected pokes, ``update`` runs
one; both orders give the same result because the filter state only changes in ``update``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from multiscope_estimator.core.sensing.pairing import StreamPairer
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.poke_detector import DetectedPoke, DetectorConfig, PokeDetector
from multiscope_estimator.core.sensing.sensor import from_franka

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PipelineConfig:
    """Pairing tolerance (ns), detector and filter settings, and the filter seed."""

    pairing_tolerance_ns: int = 5_000_000
    detector: DetectorConfig = field(default_factory=DetectorConfig)
    filter: MultiScopeConfig = field(default_factory=MultiScopeConfig)
    seed: int = 0
    time_jump_ns: int = 1_000_000_000  # a stamp this much older than its stream's newest: the source restarted


class PokeFilter(Protocol):
    """What the pipeline needs of the filter: one update per detected poke (``MultiScope`` or a proxy of it)."""

    def update(self, poke: Poke) -> ActionResult:
        """Run the filter on one poke."""
        ...


class EstimationPipeline:
    """Stateful pipeline: ``feed_joint_state`` / ``feed_wrench`` in, ``DetectedPoke`` and ``ActionResult`` out."""

    def __init__(
        self,
        tool: ObjectModel,
        probe: ObjectModel,
        kinematics: tuple[ArmKinematics, ArmKinematics],
        config: PipelineConfig,
        filter_factory: Callable[[], PokeFilter] | None = None,
    ) -> None:
        """``filter_factory`` makes the filter of each estimation; default an in-process ``MultiScope``.

        The live node passes one that runs the same ``MultiScope`` in a worker process (``node/remote_filter.py``).
        """
        self.models = (tool, probe)
        self.kinematics = kinematics
        self.config = config
        self._factory = filter_factory or self._local_filter
        self.reset()

    def _local_filter(self) -> PokeFilter:
        return MultiScope(*self.models, self.config.filter, np.random.default_rng(self.config.seed))

    def reset(self) -> None:
        """Start a new estimation (same seed: a restarted run reproduces the same estimates)."""
        self.pairer = StreamPairer(self.config.pairing_tolerance_ns)
        self.detector = PokeDetector(self.config.detector)
        self.filter = self._factory()
        self.pokes: list[DetectedPoke] = []
        self.results: list[ActionResult] = []
        self.time_jumps = 0

    def feed_joint_state(self, arm: int, stamp_ns: int, q: Array) -> list[DetectedPoke]:
        """Joint positions of ``arm`` (0 tool, 1 probe) at ``stamp_ns``."""
        return self._feed(("js0", "js1")[arm], stamp_ns, np.asarray(q, dtype=np.float64))

    def feed_wrench(self, arm: int, stamp_ns: int, wrench_franka: Array) -> list[DetectedPoke]:
        """libfranka-convention EE wrench (6,) of ``arm`` at ``stamp_ns``."""
        return self._feed(("w0", "w1")[arm], stamp_ns, np.asarray(wrench_franka, dtype=np.float64))

    def _feed(self, stream: str, stamp_ns: int, value: Array) -> list[DetectedPoke]:
        latest = self.pairer.latest(stream)
        if latest is not None and latest - stamp_ns > self.config.time_jump_ns:
            # the source restarted (a simulator, a driver, a bag played again): its clock started over. Stale
            # buffers would reject every new sample as "not increasing"; start the streams afresh, keep the filter.
            self.pairer.clear()
            self.detector.reset()
            self.time_jumps += 1
        done = []
        for s in self.pairer.add(stream, stamp_ns, value):
            w_T_ee = np.array([self.kinematics[0].fk(s.q[0]), self.kinematics[1].fk(s.q[1])])
            poke = self.detector.feed(s.stamp_ns, from_franka(np.array(s.wrench_franka)), w_T_ee)
            if poke is not None:
                self.pokes.append(poke)
                done.append(poke)
        return done

    def update(self, poke: DetectedPoke) -> ActionResult:
        """Run the MultiSCOPE update of one detected poke (in detection order)."""
        result = self.filter.update(poke.poke)
        self.results.append(result)
        return result

    def prior_particles(self) -> tuple[Array, Array]:
        """The tool's and the probe's particles before the first poke, (N, 3) each (uniform weights).

        The filter's own initial draw: read from an in-process filter that has not updated yet, else made again
        (``MultiScope`` is deterministic for its seed; a filter in a worker process, the live node's, cannot be
        asked). What the first poke is ranked on, live and in simulation.
        """
        first = self.filter
        if not isinstance(first, MultiScope) or first.n_actions > 0:
            first = MultiScope(*self.models, self.config.filter, np.random.default_rng(self.config.seed))
        return first.poses[0], first.poses[1]

    @property
    def rejected(self) -> dict[str, int]:
        """Counted rejections of pairing and detection, by reason."""
        jumps = {"time_jump_backwards_reset": self.time_jumps} if self.time_jumps else {}
        return {**self.pairer.rejected, **self.detector.rejected, **jumps}
