"""Each deviation of the ``cell`` fidelity is there, at its magnitude, against answers worked out independently."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest
import trimesh

from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from panda_sim_bridge.core.actions import plan_actions, run_pokes
from panda_sim_bridge.core.cell_effects import CellEffects, GraspSpring, arm_as_it_stands, offset_surface
from panda_sim_bridge.core.config import SimConfig
from panda_sim_bridge.core.contact import force_direction, poke_contact, ramp
from panda_sim_bridge.core.coupled import base_matrix
from panda_sim_bridge.core.fidelity import (
    DEVIATIONS,
    Fidelity,
    Friction,
    WrenchSensing,
    cell,
    control_rate_hz,
    fidelity_named,
)
from panda_sim_bridge.core.sim import PandaSim
from panda_sim_bridge.core.wrench_model import FrankaWrench


def test_names_switch_each_deviation_alone() -> None:
    assert Fidelity().is_ideal and fidelity_named("ideal") == Fidelity()
    full = cell()
    assert full.name == "cell" and all(getattr(full, d).enabled for d in DEVIATIONS)
    for d in DEVIATIONS:
        alone = full.only(d)
        assert alone.name == d == fidelity_named(d).name
        assert [x for x in DEVIATIONS if getattr(alone, x).enabled] == [d]
    assert fidelity_named("friction+grasp").name == "friction+grasp"
    with pytest.raises(ValueError, match="unknown fidelity"):
        fidelity_named("friction+wobble")
    assert control_rate_hz(full) == 1000 and control_rate_hz(Fidelity()) == 100


def test_the_contact_force_stays_inside_the_friction_cone() -> None:
    """Sticks along the approach inside the cone; slides on the cone's edge outside it; never beyond atan(mu)."""
    n = np.array([0.0, 0.0, 1.0])  # the tool's outward normal
    mu = 0.3
    inside = np.array([np.sin(0.2), 0.0, -np.cos(0.2)])  # 11.5 deg from the inward normal < atan(0.3) = 16.7 deg
    d, sticks = force_direction(inside, n, mu)
    assert sticks and np.allclose(d, inside)
    outside = np.array([np.sin(0.6), 0.0, -np.cos(0.6)])  # 34 deg: slides
    d, sticks = force_direction(outside, n, mu)
    assert not sticks
    np.testing.assert_allclose(np.degrees(np.arccos(-d @ n)), np.degrees(np.arctan(mu)), atol=1e-9)  # on the edge
    assert d[0] > 0 and abs(d[1]) < 1e-12  # its tangential part along the slide
    rng = np.random.default_rng(0)
    friction = Friction(enabled=True)
    angles, forces = [], []
    for _ in range(500):  # pushes planned along the true normal, executed tilted by up to 15 deg
        c = poke_contact(friction, mu, n, None, 3.0, rng)
        angles.append(np.degrees(np.arccos(-c.direction_w @ n)))
        forces.append(c.threshold_n)
    assert max(angles) <= np.degrees(np.arctan(mu)) + 1e-9
    assert np.percentile(angles, 90) > 8.0  # the force really leaves the normal
    assert min(forces) >= 2.0 and max(forces) <= 5.0 and np.std(forces) > 0.5


def test_the_force_ramps_up_without_a_step() -> None:
    assert ramp(0.0, 0.15) == 0.0 and ramp(0.15, 0.15) == 1.0 and ramp(1.0, 0.15) == 1.0
    steps = np.diff([ramp(t, 0.15) for t in np.arange(0.0, 0.2, 0.001)])
    assert steps.min() >= 0.0 and steps.max() < 0.011  # at most 1.1 % of the threshold per millisecond


def test_a_grasp_deflects_under_a_poke_and_springs_back() -> None:
    """3 N at the EE origin and 0.3 N m: 0.2-0.5 mm and 0.3-1 deg, then back to zero when the load goes."""
    g = Fidelity().grasp
    spring = GraspSpring(g.stiffness_n_per_m, g.stiffness_nm_per_rad, g.time_constant_s)
    load = np.array([3.0, 0.0, 0.0, 0.0, 0.3, 0.0])
    for _ in range(200):
        loaded = spring.step(load, 0.001)
    assert 2e-4 <= loaded[0, 3] <= 5e-4
    assert 0.3 <= np.degrees(np.arccos(loaded[0, 0])) <= 1.0
    for _ in range(200):
        back = spring.step(np.zeros(6), 0.001)
    np.testing.assert_allclose(back, np.eye(4), atol=1e-6)  # 1 um, 6e-5 deg


@pytest.fixture(scope="module")
def grasp_poke() -> Iterator[tuple[PandaSim, list[tuple[int, np.ndarray]]]]:
    fid = fidelity_named("grasp")
    sim = PandaSim(SimConfig(fidelity=fid), np.random.default_rng(3), cell_rng=np.random.default_rng(4))
    sim.settle(0.3)
    actions = plan_actions(sim, 1, np.random.default_rng(5))
    log: list[tuple[int, np.ndarray]] = []
    run_pokes(sim, actions, lambda s: log.append((s.time_ns, np.linalg.inv(s.ee_pose(0)) @ s.object_pose(0))))
    yield sim, log
    sim.close()


def test_the_simulated_tool_moves_in_its_grasp(grasp_poke: tuple[PandaSim, list[tuple[int, np.ndarray]]]) -> None:
    sim, log = grasp_poke
    (p,) = sim.pokes
    rest = se2_to_matrix(sim.in_hand[0])
    during = [m for t, m in log if p.contact_start_ns + 100_000_000 < t < p.contact_end_ns]
    after = [m for t, m in log if t > p.contact_end_ns + 300_000_000]
    shift = max(np.linalg.norm(m[:3, 3] - rest[:3, 3]) for m in during)
    assert 1e-4 < shift < 1e-3  # the object moved in the hand under the poke (a rigid grasp: 0)
    assert np.linalg.norm(after[-1][:3, 3] - rest[:3, 3]) < 2e-5  # ... and sprang back


def test_a_frankas_wrench_bias_moves_with_the_configuration() -> None:
    """The offset changes by a large share of its 0.2-0.8 N over a 0.3 rad move; zeroing at one pose leaves it."""
    cfg = WrenchSensing(enabled=True)
    model = FrankaWrench(cfg, np.random.default_rng(1))
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
    still = model.offset(q, np.zeros(7))
    assert 0.1 < np.linalg.norm(still[:3]) < 1.2
    rng = np.random.default_rng(2)
    elsewhere = np.array([model.offset(q + rng.uniform(-0.5, 0.5, 7), np.zeros(7)) for _ in range(50)])
    assert np.linalg.norm(elsewhere[:, :3] - still[:3], axis=1).mean() > 0.1  # what zeroing at q leaves elsewhere
    near = model.offset(q + 1e-3, np.zeros(7))  # between the static window and the contact: millimetres
    assert np.linalg.norm(near[:3] - still[:3]) < 0.01
    moving = model.offset(q, np.full(7, 0.1))  # the friction part that shows only while a joint moves
    assert np.linalg.norm(moving[:3] - still[:3]) > 0.02
    # white noise of the datasheet's order on what is reported, after the driver's low-pass
    jac = np.vstack([np.eye(6), np.zeros((1, 6))]).T  # any full-rank (6, 7): the gain error is off by default
    samples = np.array([model.measure(np.zeros(6), q, np.zeros(7), 0.001, jac) for _ in range(4000)])
    np.testing.assert_allclose(samples[:, :3].std(axis=0), cfg.noise_force_n, rtol=0.1)
    np.testing.assert_allclose(samples[:, :3].mean(axis=0), still[:3], atol=0.005)


def test_the_drivers_low_pass_delays_a_step() -> None:
    cfg = WrenchSensing(enabled=True, noise_force_n=0.0, noise_torque_nm=0.0, bias_force_n=(0.0, 0.0),
                        bias_torque_nm=(0.0, 0.0))  # fmt: skip
    model = FrankaWrench(cfg, np.random.default_rng(2))
    jac = np.vstack([np.eye(6), np.zeros((1, 6))]).T
    q, step = np.zeros(7), np.array([0.0, 0.0, 3.0, 0.0, 0.0, 0.0])
    model.measure(np.zeros(6), q, np.zeros(7), 0.001, jac)
    first = model.measure(step, q, np.zeros(7), 0.001, jac)[2]
    tau = 1.0 / (2 * np.pi * cfg.cutoff_hz)
    np.testing.assert_allclose(first, 3.0 * 0.001 / (0.001 + tau), rtol=1e-9)  # a first-order filter's first step


def test_encoders_are_noisy_at_their_sigma() -> None:
    effects = CellEffects(fidelity_named("encoders"), np.random.default_rng(3), 1000)
    q = np.linspace(-1.0, 1.0, 9)
    errors = np.array([effects.joints(q) - q for _ in range(2000)])
    np.testing.assert_allclose(errors.std(), 1e-4, rtol=0.05)
    assert np.array_equal(CellEffects(Fidelity(), np.random.default_rng(3), 100).joints(q), q)


def test_the_probe_arm_stands_off_its_calibration() -> None:
    """2 mm and 0.2 deg in a random direction per run; the told base itself where the residual is off."""
    told = SimConfig().arms[1]
    residual = cell().base_residual
    shifts = []
    for seed in range(20):
        true = base_matrix(arm_as_it_stands(told, residual, np.random.default_rng(seed)))
        delta = np.linalg.inv(base_matrix(told)) @ true
        shifts.append(true[:3, 3] - base_matrix(told)[:3, 3])
        np.testing.assert_allclose(np.linalg.norm(shifts[-1]), 2e-3, rtol=1e-6)
        np.testing.assert_allclose(np.degrees(np.arccos((np.trace(delta[:3, :3]) - 1) / 2)), 0.2, rtol=1e-3)
    assert np.linalg.matrix_rank(np.array(shifts), tol=1e-4) == 3  # every direction
    off = fidelity_named("ideal").base_residual
    assert arm_as_it_stands(told, off, np.random.default_rng(0)) == told


def test_objects_as_made_are_offset_from_the_model() -> None:
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.01)  # its vertex normals are radial
    made = offset_surface(sphere, 3e-4)
    np.testing.assert_allclose(np.linalg.norm(made.vertices, axis=1), 0.0103, atol=2e-6)
    box = trimesh.creation.box((0.02, 0.02, 0.02))  # sharp corners: a face moves by 1/sqrt(3) of the offset
    np.testing.assert_allclose(offset_surface(box, 3e-4).bounds, box.bounds * (1 + 3e-4 / np.sqrt(3) / 0.01))
    effects = CellEffects(fidelity_named("mesh_tolerance"), np.random.default_rng(4), 100)
    assert all(0 < abs(o) <= 3e-4 for o in effects.mesh_offsets_m)
