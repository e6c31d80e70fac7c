"""The poke detector against hand-built 1 kHz signals whose onsets, releases, bias and noise are known."""

from __future__ import annotations

import numpy as np
import pytest

from multiscope_estimator.core.sensing.poke_detector import DetectedPoke, DetectorConfig, PokeDetector

RATE = 1000
BIAS = np.array([0.3, -0.2, 4.9, 0.01, -0.02, 0.0])  # a held object's weight: zeroed away by the static window
SIGMA = 0.02  # N and N m per axis, a real Franka's order (0.013-0.03 N)


def _poses(n: int, drift_m_per_s: float = 0.0) -> np.ndarray:
    """EE poses of both arms for n samples: still, or the tool EE drifting along x."""
    out = np.tile(np.eye(4), (n, 2, 1, 1))
    out[:, 0, 0, 3] = np.arange(n) / RATE * drift_m_per_s
    return out


def _signal(
    rng: np.random.Generator, static_s: float, contact_s: float, force: float, after_s: float = 0.3
) -> tuple[np.ndarray, int, int]:
    """Wrenches (n, 2, 6): bias + noise, with a ``force`` N step along the tool's z (and its reaction on the probe)
    from sample ``on`` to ``off`` (exclusive); returns the signal and those indices."""
    n_static, n_contact, n_after = round(static_s * RATE), round(contact_s * RATE), round(after_s * RATE)
    n = n_static + n_contact + n_after
    w = BIAS + rng.normal(0.0, SIGMA, (n, 2, 6))
    on, off = n_static, n_static + n_contact
    w[on:off, 0, 2] += force
    w[on:off, 1, 2] -= force
    return w, on, off


def _run(detector: PokeDetector, w: np.ndarray, poses: np.ndarray, t0_ns: int = 0) -> list[tuple[int, DetectedPoke]]:
    found = []
    for i in range(len(w)):
        poke = detector.feed(t0_ns + i * 1_000_000, w[i], poses[i])
        if poke is not None:
            found.append((i, poke))
    return found


def test_onset_release_zeroing_and_sigma_m() -> None:
    rng = np.random.default_rng(0)
    w, on, off = _signal(rng, static_s=0.5, contact_s=0.3, force=2.0)
    ((released_at, poke),) = _run(PokeDetector(DetectorConfig()), w, _poses(len(w)))
    assert poke.start_ns == on * 1_000_000  # the first sample above onset_force
    assert poke.end_ns == (off - 1) * 1_000_000  # the last sample above release_force
    assert released_at == off  # reported at the first sample below release_force
    assert poke.contact_samples == off - on
    # zeroed by the static window's mean: the step itself, within the noise of the mean
    np.testing.assert_allclose(poke.poke.wrench_ee[0], [0, 0, 2.0, 0, 0, 0], atol=5 * SIGMA / np.sqrt(200))
    np.testing.assert_allclose(poke.poke.wrench_ee[1], [0, 0, -2.0, 0, 0, 0], atol=5 * SIGMA / np.sqrt(200))
    # Sigma_m of the static window (its last 0.3 s less the 20 ms guard): the noise variance, per axis
    assert 250 <= poke.static_samples <= 300
    for arm in range(2):
        var = np.diag(poke.poke.wrench_cov[arm])
        np.testing.assert_allclose(var, SIGMA**2, rtol=0.3)
        off_diag = poke.poke.wrench_cov[arm] - np.diag(var)
        assert np.abs(off_diag).max() < 0.3 * SIGMA**2


def test_hysteresis_between_onset_and_release() -> None:
    """A force that falls to 0.45 N (below onset 0.6, above release 0.3) is still the same contact."""
    rng = np.random.default_rng(1)
    w, on, off = _signal(rng, static_s=0.5, contact_s=0.4, force=2.0)
    w[on + 200 : off, 0, 2] += 0.45 - 2.0  # the second half of the contact at 0.45 N
    w[on + 200 : off, 1, 2] -= 0.45 - 2.0
    found = _run(PokeDetector(DetectorConfig()), w, _poses(len(w)))
    assert len(found) == 1 and found[0][1].contact_samples == off - on


def test_two_pokes_each_zeroed_by_its_own_window() -> None:
    """The arm moves between pokes and the load turns with it: each poke subtracts the window just before it."""
    rng = np.random.default_rng(2)
    first, _, _ = _signal(rng, static_s=0.5, contact_s=0.2, force=1.5)
    second, _, _ = _signal(rng, static_s=0.6, contact_s=0.2, force=3.0)
    second[:, 0, :3] += [0.0, 0.8, -0.4]  # the held object's weight in the EE frame after the move
    w = np.concatenate([first, second])
    poses = _poses(len(w))
    start = len(first)
    poses[start : start + 100, 0, 0, 3] = np.linspace(0.0, 0.01, 100)  # the tool EE moves 1 cm in 0.1 s...
    poses[start + 100 :, 0, 0, 3] = 0.01  # ... then holds still
    found = _run(PokeDetector(DetectorConfig()), w, poses)
    assert [round(float(p.poke.wrench_ee[0, 2]), 1) for _, p in found] == [1.5, 3.0]
    np.testing.assert_allclose(found[1][1].poke.wrench_ee[0, :2], 0.0, atol=0.01)


@pytest.mark.parametrize(
    ("case", "reason"),
    [
        ("gap", "input_gap_during_contact"),
        ("short", "contact_too_short"),
        ("never_released", "contact_never_released"),
        ("moved", "moved_during_contact"),
    ],
)
def test_rejected_contacts_are_counted(case: str, reason: str) -> None:
    rng = np.random.default_rng(3)
    cfg = DetectorConfig(max_contact_s=1.0)
    contact_s = {"short": 0.02, "never_released": 1.5}.get(case, 0.3)
    w, on, _ = _signal(rng, static_s=0.5, contact_s=contact_s, force=2.0)
    poses = _poses(len(w))
    stamps = np.arange(len(w)) * 1_000_000
    if case == "gap":
        stamps[on + 100 :] += 200_000_000  # the arm went silent for 0.2 s inside the contact
    if case == "moved":
        poses[on + 50 :, 0, 0, 3] += 0.002  # the tool EE moved 2 mm during the contact
    detector = PokeDetector(cfg)
    found = [detector.feed(int(t), w[i], poses[i]) for i, t in enumerate(stamps)]
    assert not [p for p in found if p is not None]
    assert detector.rejected.get(reason) == 1, detector.rejected


def test_a_retract_before_release_ends_the_contact() -> None:
    """A Franka's estimate shifts as soon as a joint moves: the arm retracts before the force reads below release.

    The still part of the contact (up to ``guard_s`` before the motion) is the poke, its force the step's; the
    moving part, where the force reads a friction offset, is left out.
    """
    rng = np.random.default_rng(6)
    w, _, off = _signal(rng, static_s=0.5, contact_s=0.3, force=2.0)
    w[off:, 1, :3] += [0.5, 0.0, 0.0]  # the probe arm's moving-friction offset: the zeroed force stays above release
    poses = _poses(len(w))
    poses[off:, 1, 0, 3] = np.arange(len(w) - off) / RATE * 0.05  # ... as it retracts at 5 cm/s
    detector = PokeDetector(DetectorConfig())
    ((released_at, poke),) = _run(detector, w, poses)
    assert off < released_at < off + 30  # when the probe EE had moved motion_tolerance
    assert poke.end_ns < off * 1_000_000  # the contact ended before the motion
    np.testing.assert_allclose(poke.poke.wrench_ee[:, 2], [2.0, -2.0], atol=0.01)
    np.testing.assert_allclose(poke.poke.wrench_ee[1, :2], 0.0, atol=0.01)  # no offset of the retract in it
    assert detector.rejected == {}


def test_a_moving_arm_does_not_arm_the_detector() -> None:
    """Inertial loads of a moving arm are not contact: no static window, no poke."""
    rng = np.random.default_rng(4)
    w, _, _ = _signal(rng, static_s=0.5, contact_s=0.3, force=2.0)
    assert _run(PokeDetector(DetectorConfig()), w, _poses(len(w), drift_m_per_s=0.05)) == []


def test_noise_alone_is_never_a_poke() -> None:
    rng = np.random.default_rng(5)
    w = BIAS + rng.normal(0.0, SIGMA, (5 * RATE, 2, 6))
    detector = PokeDetector(DetectorConfig())
    assert _run(detector, w, _poses(len(w))) == []
    assert detector.rejected == {}


def test_a_window_longer_than_its_first_buffer_is_zeroed_by_exactly_its_samples() -> None:
    """A 2 s static window at 1 kHz (2,000 samples, twice the detector's first buffer, which must grow and wrap):
    bias and Sigma_m are those of exactly the samples 20 ms to 2 s before the onset, computed here directly."""
    rng = np.random.default_rng(3)
    config = DetectorConfig(static_window_s=2.0)
    w, on, off = _signal(rng, static_s=4.5, contact_s=0.3, force=2.0)
    ((_, poke),) = _run(PokeDetector(config), w, _poses(len(w)))
    window = w[on - 2000 : on - 20 + 1]  # stamps from on - 2 s to on - guard, both ends kept
    assert poke.static_samples == len(window) == 1981
    for arm in range(2):
        np.testing.assert_allclose(poke.poke.wrench_cov[arm], np.cov(window[:, arm], rowvar=False), rtol=1e-9)
    steady = w[on + round(0.2 * (off - on)) : off]
    expected = steady.mean(axis=0) - window.mean(axis=0)
    np.testing.assert_allclose(poke.poke.wrench_ee, expected, atol=1e-12)
