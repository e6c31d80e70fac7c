"""How far the simulated cell departs from the estimator's own model: ``ideal`` (none) or ``cell`` (a real cell's).

``ideal`` is the simulator the estimator was built against: a constant 3 N push along the true surface normal, a
rigid grasp, exact joints and bases, 0.01 N / 0.001 N m white noise at 100 Hz, the meshes the estimator is given.
``cell`` switches on every deviation below, each with its magnitude and the source of that magnitude; every one can
be switched alone (``Fidelity.only``), which is how the accuracy benchmark says which costs what.

What is not here: the pokes are still executed with the true mesh (the cell ray-casts it and turns the probe to the
true normal, ``actions.plan_line_action``); misses as free-space evidence are the poke executor's (issue 51).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

DEVIATIONS = ("friction", "grasp", "wrench_sensing", "encoders", "base_residual", "mesh_tolerance")
CELL_STREAM = 49  # the second word of a run's fidelity seed ([run seed, CELL_STREAM]): its own stream of draws


@dataclass(frozen=True)
class Friction:
    """The contact force from the probe's push against the tool's surface with Coulomb friction (``contact.py``).

    Attributes:
        enabled: off: the ideal push, ``force_n[0]`` along the true inward normal, a step.
        mu: the range the run's friction coefficient is drawn from (uniform); 0.2-0.6 for steel and aluminium on
            steel, dry to lightly oiled (the issue's figure; the paper's tools are machined metal).
        force_n: the range (N) each poke's guarded-move threshold is drawn from: the push stops there (2-5 N).
        ramp_s: time (s) the force takes to rise from 0 to the threshold: a guarded move at about 1 cm/s into a
            contact stiffness of a few hundred N/m (probe, grasp and arm in series) needs 0.1-0.3 s.
        approach_tilt_deg: a push chosen from the true normal (the planner's) is executed tilted from it by up to
            this (uniform in the cone, random direction): on a real cell the direction comes from an estimate and
            a surface is not flat under a 2-3 mm tip. A commanded line (the active policy's) keeps its direction.

    """

    enabled: bool = False
    mu: tuple[float, float] = (0.2, 0.6)
    force_n: tuple[float, float] = (2.0, 5.0)
    ramp_s: float = 0.15
    approach_tilt_deg: float = 15.0


@dataclass(frozen=True)
class Grasp:
    """Each object held through a spring-damper in its gripper, and the ``slip`` fault.

    Attributes:
        enabled: off: a rigid grasp.
        stiffness_n_per_m / stiffness_nm_per_rad: translational and rotational stiffness of the grasp at the EE
            origin: 3 N deflects it 0.375 mm, and 3 N at 10 cm (0.3 N m) 0.69 deg (the issue's 0.2-0.5 mm and
            0.3-1 deg for a Franka Hand's rubber-padded fingers).
        time_constant_s: the deflection follows the load with this first-order lag (the damper).
        slip_probability: the ``slip`` fault (not part of ``cell``): after each poke, with this probability, the
            grasp slips permanently by up to ``slip_max_m`` and ``slip_max_rad`` in the EE x-z plane.

    """

    enabled: bool = False
    stiffness_n_per_m: float = 8000.0
    stiffness_nm_per_rad: float = 25.0
    time_constant_s: float = 0.02
    slip_probability: float = 0.0
    slip_max_m: float = 1e-3
    slip_max_rad: float = 0.017453292519943295


@dataclass(frozen=True)
class WrenchSensing:
    """A Franka's external-wrench estimate, as franka_ros2 publishes it (``wrench_model.py``).

    Attributes:
        enabled: off: the exact wrench plus the ideal simulator's white noise.
        noise_force_n / noise_torque_nm: per-sample white noise (1 sigma per axis): the datasheet's 0.035 N RMS,
            and the 0.003-0.008 N m a real arm shows at rest.
        bias_force_n / bias_torque_nm: ranges (drawn per arm and run) of the configuration-dependent offset left by
            joint friction the dynamics model cannot see (franka_ros issue 404: 0.2-0.8 N).
        bias_joint_rate: how fast that offset changes with the joints (rad^-1): over a 0.1 rad move it changes by
            about a third of its amplitude.
        motion_bias_fraction: the part of the offset that appears only while a joint moves (friction's sign).
        gain_error: 1-sigma relative error of each joint torque sensor (per arm and run), seen at the wrist through
            the arm's Jacobian (``wrench_model.FrankaWrench.gain_error``). Off (0) in ``cell``: the issue's model is
            noise, bias and low-pass; at 0.02 the torques' error (a force times the arm's levers, not a share of the
            torque as the estimator's offset model has it) takes random-truth wrench runs from 0.004-0.02 cm to
            1-3 cm (seeds 1001, 1002; docs/TUNING.md). Kept as a parameter for that work.
        cutoff_hz: the first-order low-pass the driver applies (libfranka's default cutoff, 100 Hz).
        rate_hz: the rate the cell samples and publishes the arms at (franka_ros2: 1 kHz).

    """

    enabled: bool = False
    noise_force_n: float = 0.035
    noise_torque_nm: float = 0.005
    bias_force_n: tuple[float, float] = (0.2, 0.8)
    bias_torque_nm: tuple[float, float] = (0.02, 0.08)
    bias_joint_rate: float = 3.0
    motion_bias_fraction: float = 0.3
    gain_error: float = 0.0
    cutoff_hz: float = 100.0
    rate_hz: int = 1000


@dataclass(frozen=True)
class Encoders:
    """Measured joint positions: per-sample noise ``sigma_rad`` (1 sigma).

    1e-4 rad: about the FR3 datasheet's +-0.1 mm pose repeatability at a 1 m reach.
    """

    enabled: bool = False
    sigma_rad: float = 1e-4


@dataclass(frozen=True)
class BaseResidual:
    """The probe arm's base off what the estimator is told, in a random direction per run.

    ``translation_m`` (2 mm) and ``rotation_rad`` (0.2 deg, about a random axis): a good hand-eye / ICP
    calibration; the paper measured 3-7 mm left after its ICP on the real cell (the benchmark sweeps 0-7 mm).
    """

    enabled: bool = False
    translation_m: float = 2e-3
    rotation_rad: float = 0.0034906585039886592


@dataclass(frozen=True)
class MeshTolerance:
    """The simulated objects as made: their surfaces offset from the estimator's meshes.

    The offset is drawn per object and run, uniform in +-``offset_max_m`` (0.3 mm: a machined or cast part's
    tolerance). Vertices move along their normals (``cell_effects.offset_surface``): faces move by up to the offset,
    faces meeting at sharp edges by less; edges are not otherwise rounded.
    """

    enabled: bool = False
    offset_max_m: float = 3e-4


@dataclass(frozen=True)
class Fidelity:
    """The simulated cell's departures from the estimator's model; ``Fidelity()`` is ``ideal``."""

    friction: Friction = field(default_factory=Friction)
    grasp: Grasp = field(default_factory=Grasp)
    wrench_sensing: WrenchSensing = field(default_factory=WrenchSensing)
    encoders: Encoders = field(default_factory=Encoders)
    base_residual: BaseResidual = field(default_factory=BaseResidual)
    mesh_tolerance: MeshTolerance = field(default_factory=MeshTolerance)

    @property
    def name(self) -> str:
        """``ideal``, ``cell``, or the deviations on, joined by ``+``."""
        on = [d for d in DEVIATIONS if getattr(self, d).enabled]
        return "ideal" if not on else "cell" if len(on) == len(DEVIATIONS) else "+".join(on)

    @property
    def is_ideal(self) -> bool:
        """No deviation is on."""
        return self.name == "ideal"

    def only(self, deviation: str) -> Fidelity:
        """The same magnitudes with only ``deviation`` on."""
        if deviation not in DEVIATIONS:
            raise ValueError(f"unknown deviation {deviation!r} (one of {', '.join(DEVIATIONS)})")
        return replace(self, **{d: replace(getattr(self, d), enabled=d == deviation) for d in DEVIATIONS})


def cell() -> Fidelity:
    """Every deviation on at its default magnitude."""
    ideal = Fidelity()
    return replace(ideal, **{d: replace(getattr(ideal, d), enabled=True) for d in DEVIATIONS})


def fidelity_named(name: str) -> Fidelity:
    """``ideal``, ``cell``, or ``cell`` with only the named deviations on (``friction+grasp``); one-line error else."""
    if name == "ideal":
        return Fidelity()
    if name == "cell":
        return cell()
    parts = name.split("+")
    unknown = [p for p in parts if p not in DEVIATIONS]
    if unknown:
        raise ValueError(f"unknown fidelity {name!r}: ideal, cell, or deviations joined by + ({', '.join(DEVIATIONS)})")
    full = cell()
    return replace(full, **{d: replace(getattr(full, d), enabled=d in parts) for d in DEVIATIONS})


def control_rate_hz(fidelity: Fidelity, ideal_hz: int = 100) -> int:
    """The rate the cell samples and publishes the arms at: the Franka's where its wrench is modelled."""
    return fidelity.wrench_sensing.rate_hz if fidelity.wrench_sensing.enabled else ideal_hz


def with_base_residual(fidelity: Fidelity, translation_m: float, rotation_rad: float) -> Fidelity:
    """``fidelity`` with the base residual on at the given magnitude (the benchmark's sweep)."""
    residual = BaseResidual(True, translation_m, rotation_rad)
    return replace(fidelity, base_residual=residual)
