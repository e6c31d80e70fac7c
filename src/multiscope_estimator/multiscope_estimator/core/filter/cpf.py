"""CPFGrasp: the contact particle filter for a grasped object, batched over OPPs x CLPs.

For every object pose particle (OPP) ``ee_T_obj`` the filter keeps ``n_clp`` contact location particles (CLPs) on
the object's surface, in the object frame (the object does not slip, so they stay valid when the OPP moves). One step:
motion (uniform step of at most ``step * max(step_min_scale, step_decay**k)`` per axis at
CPF step k, snapped to the nearest surface sample), measurement (the exact
friction-cone fit of ``contact.fit_contact`` at each CLP, in the EE frame), and low-variance resampling per OPP.
CLP weights follow SCOPE: ``w ~ exp(spread * loss / qp_scaler)``, normalised in log space.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.contact import ContactFit, contact_jacobian, fit_contact
from multiscope_estimator.core.filter.resample import low_variance_resample
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import rotate_vectors, transform_points

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CpfConfig:
    """CPFGrasp settings (SCOPE reference values where it has them)."""

    mu: float = 0.4
    n_edges: int = 8
    step: float = 5e-3
    step_decay: float = 1.0
    step_min_scale: float = 0.2
    spread: float = -0.5
    qp_scaler: float = 10.0

    def __post_init__(self) -> None:
        if self.mu <= 0 or self.n_edges < 3 or self.step < 0 or self.qp_scaler <= 0:
            raise ValueError("CPF needs mu > 0, n_edges >= 3, step >= 0, qp_scaler > 0")
        if not 0 < self.step_decay <= 1 or not 0 < self.step_min_scale <= 1:
            raise ValueError("CPF step_decay and step_min_scale must be in (0, 1]")


@dataclass(frozen=True)
class ClpSet:
    """CLPs of one object for every OPP: ``points_obj``/``normals_obj`` (n_opp, n_clp, 3), object frame."""

    points_obj: Array
    normals_obj: Array

    def take(self, opp_index: NDArray[np.intp]) -> ClpSet:
        """The CLP sets of the OPPs ``opp_index`` (follow resampled OPPs)."""
        return ClpSet(self.points_obj[opp_index], self.normals_obj[opp_index])

    @staticmethod
    def concat(a: ClpSet, b: ClpSet) -> ClpSet:
        """The OPPs of ``a`` followed by those of ``b``."""
        return ClpSet(np.concatenate([a.points_obj, b.points_obj]), np.concatenate([a.normals_obj, b.normals_obj]))


@dataclass(frozen=True)
class ClpMeasurement:
    """Measurement of every CLP: weights (n_opp, n_clp) summing to 1 per OPP; EE-frame points, forces, wrenches."""

    weights: Array
    loss: Array
    points_ee: Array
    forces_ee: Array
    wrenches_ee: Array

    def take(self, opp_index: NDArray[np.intp]) -> ClpMeasurement:
        """The measurements of the OPPs ``opp_index``."""
        return ClpMeasurement(*(x[opp_index] for x in self._fields()))

    @staticmethod
    def concat(a: ClpMeasurement, b: ClpMeasurement) -> ClpMeasurement:
        """The OPPs of ``a`` followed by those of ``b``."""
        return ClpMeasurement(*(np.concatenate([x, y]) for x, y in zip(a._fields(), b._fields(), strict=True)))

    def _fields(self) -> tuple[Array, Array, Array, Array, Array]:
        return self.weights, self.loss, self.points_ee, self.forces_ee, self.wrenches_ee


def per_poke(tool: list[ClpSet], probe: list[ClpSet]) -> list[list[ClpSet]]:
    """Per-object lists of CLP sets per earlier poke to one [tool, probe] list per poke."""
    return [[t, p] for t, p in zip(tool, probe, strict=True)]


def _fit(
    clps: ClpSet, ee_T_obj: Array, wrench_ee: Array, weight: Array, config: CpfConfig
) -> tuple[Array, Array, ContactFit]:
    """EE-frame CLP points, their weights (n_opp, n_clp) and the contact fits."""
    points_ee = transform_points(ee_T_obj, clps.points_obj)
    normals_ee = rotate_vectors(ee_T_obj, clps.normals_obj)
    fit = fit_contact(points_ee, normals_ee, wrench_ee, weight, config.mu, config.n_edges)
    log_w = config.spread * fit.loss / config.qp_scaler
    log_w -= log_w.max(axis=-1, keepdims=True)
    w = np.exp(log_w)
    w /= w.sum(axis=-1, keepdims=True)
    return points_ee, w, fit


def measure(clps: ClpSet, ee_T_obj: Array, wrench_ee: Array, weight: Array, config: CpfConfig) -> ClpMeasurement:
    """Fit every CLP of every OPP (``ee_T_obj`` (n_opp, 4, 4)) to ``wrench_ee`` (6,) under ``weight`` W (6, 6)."""
    points_ee, w, fit = _fit(clps, ee_T_obj, wrench_ee, weight, config)
    wrenches = np.einsum("...ij,...j->...i", contact_jacobian(points_ee), fit.force)
    return ClpMeasurement(weights=w, loss=fit.loss, points_ee=points_ee, forces_ee=fit.force, wrenches_ee=wrenches)


def move(clps: ClpSet, model: ObjectModel, step: float, rng: np.random.Generator) -> ClpSet:
    """Motion model: uniform step of at most ``step`` (m) per axis, then snap to the nearest surface sample.

    The snap is ``ObjectModel.snap_surface`` (to within half a 0.5 mm voxel: a random walk on the samples does not
    need the exact nearest one, and the exact query was a fifth of an update).
    """
    moved = clps.points_obj + rng.uniform(-step, step, size=clps.points_obj.shape)
    points, normals = model.snap_surface(moved)
    return ClpSet(points, normals)


def run_cpf(
    clps: ClpSet,
    model: ObjectModel,
    ee_T_obj: Array,
    wrench_ee: Array,
    weight: Array,
    n_steps: int,
    config: CpfConfig,
    rng: np.random.Generator,
) -> tuple[ClpSet, ClpMeasurement]:
    """``n_steps`` >= 1 CPF steps (measure, resample, move ...) ending with a measurement of the final CLPs."""
    if n_steps < 1:
        raise ValueError("run_cpf needs n_steps >= 1")
    rows = np.arange(len(clps.points_obj))[:, None]
    for k in range(n_steps - 1):  # the steps before the last need only the CLP weights
        idx = low_variance_resample(_fit(clps, ee_T_obj, wrench_ee, weight, config)[1], rng)
        clps = ClpSet(clps.points_obj[rows, idx], clps.normals_obj[rows, idx])
        step = config.step * max(config.step_min_scale, config.step_decay**k)
        clps = move(clps, model, step, rng)
    return clps, measure(clps, ee_T_obj, wrench_ee, weight, config)
