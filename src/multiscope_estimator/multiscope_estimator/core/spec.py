"""``EstimatorSpec``: everything that defines an estimation run, as JSON, so a bag can carry it.

The live node builds its pipeline from a spec and publishes the spec (``/multiscope/config``, transient local);
offline estimation of a bag rebuilds the very same pipeline from it, so the same bag and seed give bit-identical
estimates (base poses are stored as the exact matrices the node used, URDFs as text). The input topics are stored as
the node resolved them, so a bag from any cell names its own inputs.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.geometry.objects import load_object
from multiscope_estimator.core.pipeline import EstimationPipeline, PipelineConfig, PokeFilter
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from multiscope_estimator.core.sensing.poke_detector import DetectorConfig

_FILTER_DEFAULTS = MultiScopeConfig()  # the filter's defaults, the spec's own where it names a field


@dataclass(frozen=True)
class EstimatorSpec:
    """Arms, frames, URDF texts, world_T_base matrices (row-major 16), input topics, objects and filter settings.

    ``joint_state_topics`` / ``wrench_topics``: the fully resolved input topics per arm (tool arm first); empty in
    specs recorded before they were stored (the simulator's names then apply).
    """

    arms: tuple[str, str]
    frames: tuple[str, str]
    urdfs: tuple[str, str]
    bases: tuple[tuple[float, ...], tuple[float, ...]]
    joint_state_topics: tuple[str, ...] = ()
    wrench_topics: tuple[str, ...] = ()
    tool: str = "wrench"
    probe: str = "probe"
    seed: int = 0
    n_opp: int = _FILTER_DEFAULTS.n_opp
    n_scope_steps: int = _FILTER_DEFAULTS.n_scope_steps
    n_clp_min: int = _FILTER_DEFAULTS.n_clp_min
    max_pairs_per_opp: int = _FILTER_DEFAULTS.max_pairs_per_opp
    refine: bool = _FILTER_DEFAULTS.refine.enabled  # the least-squares polish of the estimate (core/polish/refine.py)
    mu: float = 0.4
    pairing_tolerance_ns: int = 5_000_000
    onset_force: float = 0.6
    release_force: float = 0.3
    max_force: float = 200.0  # N; wrenches above it are rejected as spikes at the message boundary

    def to_json(self) -> str:
        """JSON text of the spec."""
        return json.dumps(dataclasses.asdict(self))

    @staticmethod
    def from_json(text: str) -> EstimatorSpec:
        """Parse ``to_json`` output; raises ``ValueError`` on malformed text."""
        data = json.loads(text)
        for key in ("arms", "frames", "urdfs", "joint_state_topics", "wrench_topics"):
            data[key] = tuple(data.get(key, ()))
        data["bases"] = tuple(tuple(float(v) for v in b) for b in data["bases"])
        data.setdefault("refine", False)  # a spec recorded before the polish existed was estimated without it
        return EstimatorSpec(**data)

    def pipeline_config(self) -> PipelineConfig:
        """The pipeline settings of this spec."""
        base = _FILTER_DEFAULTS
        return PipelineConfig(
            pairing_tolerance_ns=self.pairing_tolerance_ns,
            detector=DetectorConfig(onset_force=self.onset_force, release_force=self.release_force),
            filter=dataclasses.replace(
                base,
                n_opp=self.n_opp,
                n_scope_steps=self.n_scope_steps,
                n_clp_min=self.n_clp_min,
                max_pairs_per_opp=self.max_pairs_per_opp,
                refine=dataclasses.replace(base.refine, enabled=self.refine),
                cpf=dataclasses.replace(base.cpf, mu=self.mu),
            ),
            seed=self.seed,
        )

    def build(self, filter_factory: Callable[[], PokeFilter] | None = None) -> EstimationPipeline:
        """Load models and kinematics and build the pipeline (``filter_factory``: see ``EstimationPipeline``)."""
        kin = [
            ArmKinematics(u, f, np.array(b, dtype=np.float64).reshape(4, 4))
            for u, f, b in zip(self.urdfs, self.frames, self.bases, strict=True)
        ]
        return EstimationPipeline(
            load_object(self.tool), load_object(self.probe), (kin[0], kin[1]), self.pipeline_config(), filter_factory
        )
