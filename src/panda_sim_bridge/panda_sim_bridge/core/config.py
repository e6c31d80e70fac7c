"""Frozen, validated configuration of the simulation (dm_control style: timing consistency checked at build)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from panda_sim_bridge.core.fidelity import Fidelity


@dataclass(frozen=True)
class ArmConfig:
    """One arm: name, base pose in the world (x, y, z m; yaw rad), home joint positions (7, rad).

    ``base_roll_pitch`` (rad): a base tilted off the table's plane (a calibration residual); the rotation is
    yaw * pitch * roll about the fixed world axes (pybullet's and scipy's extrinsic ``xyz``).
    """

    name: str
    base_xyz: tuple[float, float, float]
    base_yaw: float
    home: tuple[float, ...]
    base_roll_pitch: tuple[float, float] = (0.0, 0.0)


def _default_arms() -> tuple[ArmConfig, ArmConfig]:
    return (
        ArmConfig("panda_1", (0.0, 0.0, 0.0), 0.0, (0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785)),
        ArmConfig("panda_2", (1.0, 0.0, 0.0), float(np.pi), (0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785)),
    )


@dataclass(frozen=True)
class PokeTiming:
    """Phases of one poke, s: approach (IK move), settle (static window for zeroing), contact, retract."""

    approach: float = 1.0
    settle: float = 0.5
    contact: float = 0.5
    retract: float = 0.5

    @property
    def total(self) -> float:
        """Duration of one poke, s."""
        return self.approach + self.settle + self.contact + self.retract


@dataclass(frozen=True)
class SimConfig:
    """Everything the simulation needs.

    Attributes:
        arms: (tool arm, probe arm).
        tool / probe: built-in object names or mesh paths (STL/OBJ/PLY, m, the object convention of
            ``multiscope_estimator.core.geometry.shapes``).
        tool_pose / probe_pose: ground-truth in-hand poses (x m, z m, theta rad) in the EE x-z plane.
        physics_rate: physics steps per second (Hz).
        control_rate: IK/target update and sampling rate (Hz); must divide ``physics_rate``.
        force: normal force of a poke, N.
        noise_percent: per-action wrench offset, sigma_F = n% |F|, sigma_T = n% |T| (paper Sec. V-C); 0 = off.
        noise_floor: always-on per-sample sensor noise (sigma_F N, sigma_T N m).
        object_mass: mass of each held object, kg (its weight shows in the wrench before zeroing).
        timing: the poke phases.
        fidelity: how far the cell departs from the estimator's model (``core.fidelity``; default ``ideal``).

    """

    arms: tuple[ArmConfig, ArmConfig] = field(default_factory=_default_arms)
    tool: str = "wrench"
    probe: str = "probe"
    tool_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    probe_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    physics_rate: int = 1000
    control_rate: int = 100
    force: float = 3.0
    noise_percent: float = 0.0
    noise_floor: tuple[float, float] = (0.01, 0.001)
    object_mass: float = 0.05
    timing: PokeTiming = field(default_factory=PokeTiming)
    fidelity: Fidelity = field(default_factory=Fidelity)

    def __post_init__(self) -> None:
        if self.physics_rate <= 0 or self.control_rate <= 0:
            raise ValueError("physics_rate and control_rate must be > 0")
        if self.physics_rate % self.control_rate != 0:
            msg = f"control_rate {self.control_rate} Hz is not a divisor of physics_rate {self.physics_rate} Hz"
            raise ValueError(msg)
        if self.force <= 0 or self.noise_percent < 0 or min(self.noise_floor) < 0 or self.object_mass <= 0:
            raise ValueError("force and object_mass must be > 0, noise settings >= 0")
        if self.arms[0].name == self.arms[1].name:
            raise ValueError("the two arms need distinct names")
        for arm in self.arms:
            if len(arm.home) != 7:
                raise ValueError(f"arm {arm.name}: home needs 7 joint positions")

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return self.physics_rate // self.control_rate
