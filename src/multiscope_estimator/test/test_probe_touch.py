"""Which point of the probe's tip leads the next poke (``core/policy/probe_touch.py``), and why it matters."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.geometry.objects import ObjectModel, tip_point
from multiscope_estimator.core.geometry.se3 import se2_to_matrix, transform_points
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.probe_touch import next_lead, past_touches
from multiscope_estimator.core.polish.starts import ContactStarts
from multiscope_estimator.core.sensing.synthetic import make_poke, poke_points

TOOL_TRUTH = np.array([0.004, -0.003, np.deg2rad(4.0)])
PROBE_TRUTH = np.array([0.004, -0.006, np.deg2rad(20.0)])
T = np.deg2rad(30.0)


def _angle(lead: np.ndarray | None) -> float:
    assert lead is not None
    assert abs(np.linalg.norm(lead) - 1.0) < 1e-12 and lead[1] == 0.0
    return float(np.arctan2(lead[0], lead[2]))


def test_the_next_touch_is_the_first_turned_farthest_from_the_earlier_ones() -> None:
    """No touch yet: the cell's default; then +30 deg from the first touch, then -30, then the first again."""
    tilts = (0.0, T, -T)
    assert np.allclose(PolicyConfig().probe_tilts, tilts)  # the default
    a = 0.4
    assert next_lead(np.zeros(0), tilts) is None
    assert np.isclose(_angle(next_lead(np.array([a]), tilts)), a + T)
    assert np.isclose(_angle(next_lead(np.array([a, a + T + 0.01]), tilts)), a - T)
    assert np.isclose(_angle(next_lead(np.array([a, a + T, a - T + 0.01]), tilts)), a)
    # a turned touch the cell could not make (it poked with the tip's end): the turn is still to come
    assert np.isclose(_angle(next_lead(np.array([a, a + 0.005]), tilts)), a + T)
    assert next_lead(np.array([a]), ()) is None


def test_touches_are_read_off_the_probe_force_in_its_ee_frame() -> None:
    """The force on the probe is minus the outward normal where it touched: its angle about y from EE z."""
    results = []
    for a in (0.3, -0.5):
        contacts = SimpleNamespace(
            weights=np.array([0.25, 0.75]), forces_ee=-2.0 * np.array([[np.sin(a), 0.0, np.cos(a)]] * 2)
        )
        results.append(SimpleNamespace(probe=SimpleNamespace(contacts=contacts)))
    results.append(
        SimpleNamespace(probe=SimpleNamespace(contacts=SimpleNamespace(weights=np.ones(1), forces_ee=np.zeros((1, 3)))))
    )
    assert np.allclose(past_touches(results), [0.3, -0.5])  # type: ignore[arg-type]


def _tips(wrench: ObjectModel, probe: ObjectModel, tilts: tuple[float, ...]) -> np.ndarray:
    """Distances (m) from the true tip of every tip ``ContactStarts`` keeps on the probe lines of analytic pokes."""
    rng = np.random.default_rng(3)
    pts, nrm = poke_points(wrench, len(tilts), rng)
    pokes = [
        make_poke(pts[k], nrm[k], TOOL_TRUTH, PROBE_TRUTH, PROBE_TIP_OBJ, rng, tilt=t) for k, t in enumerate(tilts)
    ]
    cfg = MultiScopeConfig()
    starts = ContactStarts(wrench, probe, cfg.gripper, cfg.prior_tool, cfg.prior_probe)
    rows = starts.tips(pokes, PROBE_TRUTH, 0.0, cfg.refine.sigma_line_m)
    true_tip = transform_points(se2_to_matrix(PROBE_TRUTH), tip_point(probe.mesh)[None])[0]
    return np.asarray(np.linalg.norm(starts.tip_ee[rows] - true_tip, axis=1), dtype=np.float64)


def test_turned_touches_pin_the_probe_tip_that_parallel_ones_leave_free(
    wrench: ObjectModel, probe: ObjectModel
) -> None:
    """Three pokes with the tip's end leave a strip of tips 1.7 cm long along the probe's axis (the prior's 2 cm box
    clips it); the first touch turned by +30 and -30 deg keeps a patch within 7 mm (each line is a 3 mm band: the
    tip's radius and two line tolerances), with under a third as many tips. Both keep the true tip."""
    parallel = _tips(wrench, probe, (0.0, 0.0, 0.0))
    turned = _tips(wrench, probe, (0.0, T, -T))
    assert parallel.min() < 1.5e-3 and turned.min() < 1.5e-3
    assert parallel.max() > 1.5e-2, parallel.max()
    assert turned.max() < 7e-3, turned.max()
    assert len(turned) < len(parallel) / 3, (len(turned), len(parallel))
