"""The batched friction-cone fit against scipy.optimize.nnls, and CPFGrasp against a known contact."""

from __future__ import annotations

import numpy as np
import scipy.optimize

from multiscope_estimator.core.filter.contact import fit_contact, friction_cone_edges
from multiscope_estimator.core.filter.cpf import ClpSet, CpfConfig, run_cpf
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from multiscope_estimator.core.sensing.sensor import weight_matrix


def test_batched_fit_equals_scipy_nnls_on_real_geometry(wrench: ObjectModel) -> None:
    rng = np.random.default_rng(1)
    chol_cov = np.diag([0.02, 0.03, 0.01, 1e-4, 2e-4, 1e-4])
    weight = weight_matrix(chol_cov, (0.01, 0.001))
    chol = np.linalg.cholesky(weight).T  # W = chol^T chol
    checked = 0
    for _ in range(10):  # 10 wrenches x 100 CLP problems = 1000 problems
        idx = rng.choice(len(wrench.surface_points), 100)
        ee_T_obj = se2_to_matrix(rng.uniform([-0.03, -0.03, -0.8], [0.03, 0.03, 0.8], size=(100, 3)))
        pts = np.einsum("nij,nj->ni", ee_T_obj[:, :3, :3], wrench.surface_points[idx]) + ee_T_obj[:, :3, 3]
        nrm = np.einsum("nij,nj->ni", ee_T_obj[:, :3, :3], wrench.surface_normals[idx])
        w = np.concatenate([rng.normal(0, 3, 3), rng.normal(0, 0.1, 3)])
        fit = fit_contact(pts, nrm, w, weight, 0.4, 8)
        edges = friction_cone_edges(nrm, 0.4, 8)
        for i in range(100):
            b_mat = np.vstack([edges[i].T, np.cross(pts[i], edges[i]).T])
            a, res = scipy.optimize.nnls(chol @ b_mat, chol @ w)
            ref = res**2
            assert abs(fit.objective[i] - ref) <= 1e-8 * max(ref, 1.0), i
            # the force is unique even where the edge coefficients are not
            np.testing.assert_allclose(fit.force[i], edges[i].T @ a, atol=1e-6 * (1 + np.linalg.norm(w)))
            checked += 1
    assert checked == 1000


def test_fit_recovers_force_inside_cone() -> None:
    point = np.array([[0.01, 0.0, 0.05]])
    normal = np.array([[0.0, 0.0, -1.0]])
    force = np.array([0.3, -0.2, -2.9])  # inside a mu = 0.4 cone about -z
    wrench = np.concatenate([force, np.cross(point[0], force)])
    fit = fit_contact(point, normal, wrench, np.eye(6), 0.4, 8)
    np.testing.assert_allclose(fit.force[0], force, atol=1e-12)
    assert fit.objective[0] < 1e-12


def test_cpf_finds_known_contact_on_box(box: ObjectModel) -> None:
    rng = np.random.default_rng(3)
    contact = np.array([0.02, 0.004, 0.01])  # on the +x face of the 4 x 2 x 6 cm box
    force = np.array([-3.0, 0.0, 0.0])  # 3 N normal, pushing inward
    wrench = np.concatenate([force, np.cross(contact, force)])
    n_opp, n_clp = 1, 40
    idx = rng.choice(len(box.surface_points), (n_opp, n_clp))
    clps = ClpSet(box.surface_points[idx], box.surface_normals[idx])
    weight = weight_matrix(np.zeros((6, 6)), (0.05, 0.005))
    cfg = CpfConfig(step_decay=0.85)
    _, meas = run_cpf(clps, box, se2_to_matrix(np.zeros((1, 3))), wrench, weight, 30, cfg, rng)
    mass = meas.weights[0] @ meas.points_ee[0]
    assert np.linalg.norm(mass - contact) < 2e-3
    f_est = meas.weights[0] @ meas.forces_ee[0]
    assert np.linalg.norm(f_est - force) < 0.05 * 3.0
