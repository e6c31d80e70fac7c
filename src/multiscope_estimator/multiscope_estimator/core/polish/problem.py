"""The polish's residual model: how well a pose pair (tool, probe) explains the kept pokes' contacts.

Per poke, with the probe's surface samples placed in the tool frame by
both arms' kinematics and the two in-hand poses:

- ``gap``: the smallest tool SDF over the probe's samples, in units of ``sigma_gap_m`` (touching, not penetrating);
- ``contact``: the best contact candidate among the samples within ``3 sigma_gap_m`` of the closest one: its SDF,
  its distance to each arm's measured line of action (a point force ``f`` at ``r`` gives the torque ``r x f``, so
  ``|tau - r x f| / |f|`` in m, per arm in its EE frame), and its friction-cone violation against the tool's SDF
  normal, added in quadrature (a flank or edge contact may be any point of the patch);
- a prior term per object pulling toward the filter's estimate (``prior_sigma_*``): the probe touches with one
  rounded tip along its own axis, so its turn about the tip is seen by no poke, and without the term the polish
  slides it freely (probe errors of about 1 cm on tuning seeds), while the tool is observed by the turned pokes;
- with a ``GripperModel``, the grasp's validity per object (``grasp.valid_grasps``' two conditions as hinges in units
  of ``sigma_grasp_m``: material between the pads, nothing through the palm). The prior is uniform over valid grasps,
  so the answer must be one; without the term the polish stepped 0.2-0.3 mm through the palm and was thrown away.

Written here rather than taken from a library: the residuals are this filter's contact model (their per-sample
errors one compiled loop, ``contact_errors``); the solver, in ``refine``, is SciPy's.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.grasp import GripperModel, grasp_violation
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import invert, se2_to_matrix, transform_points, wrap_angle
from multiscope_estimator.core.polish.config import RefineConfig
from multiscope_estimator.core.polish.contact_errors import contact_errors
from multiscope_estimator.core.sensing.sensor import relative_offset

Array = NDArray[np.float64]


class PokeData(Protocol):
    """What the polish needs of one poke (``multiscope.Poke`` has it).

    Both arms' ``w_T_ee`` (2, 4, 4), the zeroed wrenches on the held objects about the EE origins in EE axes
    ``wrench_ee`` (2, 6), N and N m, and their sensor noise covariances ``wrench_cov`` (2, 6, 6).
    """

    @property
    def w_T_ee(self) -> Array:  # noqa: D102
        ...

    @property
    def wrench_ee(self) -> Array:  # noqa: D102
        ...

    @property
    def wrench_cov(self) -> Array:  # noqa: D102
        ...


def line_offset_share(pokes: Sequence[PokeData], config: RefineConfig) -> float:
    """The relative wrench offset the line tolerance allows.

    ``sigma_line_rel``, or with ``estimate_line_rel`` the larger of it and the pokes' own (``sensor.relative_offset``
    of both arms' wrenches and orientations).
    """
    if not config.estimate_line_rel or not pokes:
        return config.sigma_line_rel
    wrenches = np.stack([poke.wrench_ee for poke in pokes])
    covariances = np.stack([poke.wrench_cov for poke in pokes])
    rotations = np.stack([poke.w_T_ee[:, :3, :3] for poke in pokes])
    return max(config.sigma_line_rel, relative_offset(wrenches, covariances, rotations))


class PolishProblem:
    """Residuals of pose pairs ``x`` = (tool x, z, theta, probe x, z, theta) over the pokes.

    ``batch`` evaluates m pairs over all P pokes at once: each pass's probe samples are stacked per poke (padded to
    the longest row with copies), so one SDF look-up covers every pair and poke and the finite-difference
    Jacobian costs about one evaluation instead of seven. (A loop over the pokes paid NumPy's per-call overhead
    per poke: at 8 pokes one pair's evaluation took 2x the time, a Jacobian's 1.1-1.4x.)
    """

    def __init__(
        self,
        tool: ObjectModel,
        probe: ObjectModel,
        pokes: Sequence[PokeData],
        ref: Array,
        cfg: RefineConfig,
        gripper: GripperModel | None = None,
    ):
        self.tool, self.probe, self.pokes, self.ref, self.cfg = tool, probe, pokes, ref, cfg
        self.gripper = gripper
        self.prior = np.array([*cfg.prior_sigma_tool, *cfg.prior_sigma_probe])
        self.w_T_ee = np.stack([poke.w_T_ee for poke in pokes]).reshape(-1, 2, 4, 4)  # (P, arm, 4, 4)
        self.wrench = np.stack([poke.wrench_ee for poke in pokes]).reshape(-1, 2, 6)  # (P, arm, 6)
        cell = cfg.sample_cell_m
        self.probe_points = probe.thinned_surface_points(cell) if cell > 0 else probe.surface_points
        self.samples = np.zeros((len(pokes), 0, 3))  # (P, S, 3) probe frame, padded; ``select`` fills it
        self.step = np.array([1e-4, 1e-4, 1e-3, 1e-4, 1e-4, 1e-3])  # finite-difference steps, m and rad
        self.line_rel = line_offset_share(pokes, cfg)
        self.evaluations = 0
        self._last: tuple[bytes, Array] | None = None  # the last ``residuals``' pair and values (``jacobian``)

    def _placed(self, x: Array) -> tuple[Array, Array, Array]:
        """Tool-from-probe-object transforms (m, P) per pair and poke; EE-from-tool and EE-from-probe (m,)."""
        ee_T_tool, ee_T_probe = se2_to_matrix(x[:, :3]), se2_to_matrix(x[:, 3:])
        w_T_tool = self.w_T_ee[None, :, 0] @ ee_T_tool[:, None]
        return invert(w_T_tool) @ (self.w_T_ee[None, :, 1] @ ee_T_probe[:, None]), ee_T_tool, ee_T_probe

    def select(self, x: Array) -> None:
        """The probe samples near the contact of each poke at ``x`` (6,): the candidates of the next pass."""
        pts = self.probe_points
        # one look-up per poke: over all P x M samples at once it was 1.5x slower (the look-ups' working set)
        d = np.array([self.tool.sdf(transform_points(t_T_p, pts)) for t_T_p in self._placed(x[None])[0][0]])
        d = d.reshape(len(self.pokes), len(pts))  # (P, M), also with no pokes
        near = d < d.min(axis=1, keepdims=True) + self.cfg.contact_radius_m
        self._last = None  # new samples: new residuals
        # row p: poke p's near samples in surface order, padded with copies of its first (a copy changes no minimum)
        rows, cols = np.nonzero(near)
        counts = near.sum(axis=1)
        starts = np.cumsum(counts) - counts
        order = np.repeat(cols[starts][:, None], int(counts.max(initial=0)), axis=1)
        order[rows, np.arange(len(rows)) - np.repeat(starts, counts)] = cols
        self.samples = pts[order]

    def _sample_errors(self, x: Array) -> tuple[Array, Array, Array, Array]:
        """Per pair and poke the smallest gap (m, P); per candidate sample (m, P, S) errors e and lines' tolerances.

        The gap in m; e the squared normalised error (gap, both lines, friction; inf off the contact band); the
        tolerances of the tool's and the probe's line (m), as ``lines.line_sigma`` gives them.
        """
        cfg = self.cfg
        t_T_p, ee_T_tool, ee_T_probe = self._placed(x)
        tolerances = (cfg.sigma_gap_m, cfg.sigma_line_m, self.line_rel, cfg.mu, cfg.sigma_friction)
        d, e, sigma_tool, sigma_probe = contact_errors(
            self.tool.sdf, t_T_p, ee_T_tool, ee_T_probe, self.samples, self.wrench, tolerances
        )
        d_min = d.min(axis=-1, initial=np.inf)
        return d_min, np.where(d < d_min[..., None] + 3 * cfg.sigma_gap_m, e, np.inf), sigma_tool, sigma_probe

    def batch(self, x: Array) -> Array:
        """Residuals (m, r) of pairs ``x`` (m, 6)."""
        cfg = self.cfg
        self.evaluations += len(x)
        d_min, e, _, _ = self._sample_errors(x)
        per_poke = np.stack([d_min / cfg.sigma_gap_m, np.sqrt(e.min(axis=-1, initial=np.inf))], axis=-1)
        dx = x - self.ref
        dx[:, [2, 5]] = wrap_angle(dx[:, [2, 5]])
        blocks = [per_poke.reshape(len(x), -1), dx / self.prior]
        if self.gripper is not None:
            for model, pose in ((self.tool, x[:, :3]), (self.probe, x[:, 3:])):
                blocks.append(grasp_violation(model, pose, self.gripper) / cfg.sigma_grasp_m)
        return np.concatenate(blocks, axis=1)

    def noise_cost(self, x: Array) -> float:
        """The cost the wrench offset ``line_rel`` is expected to leave at the pair ``x`` (6,) if it is the truth.

        Per poke and arm, at the candidate sample the residuals pick at ``x``, half the offset's share of the line
        tolerance's variance, 1 - (sigma_line_m / line_sigma)^2: ``line_sigma`` is built so that the offset's line
        shift has that variance, so at the truth the normalised line distance's expected square is that share.
        At most 1 per poke (both lines all offset); 0 without an offset, as on noiseless pokes. The samples are
        selected about ``x`` and restored after.
        """
        if self.line_rel == 0.0 or not self.pokes:
            return 0.0
        kept = self.samples
        self.select(x)
        _, e, sigma_tool, sigma_probe = self._sample_errors(np.asarray(x, dtype=np.float64)[None])
        self.samples = kept
        pick = np.argmin(e[0], axis=-1)[:, None]  # (P, 1): the sample each poke's residual takes
        share = [
            1.0 - np.square(self.cfg.sigma_line_m / np.take_along_axis(s[0], pick, -1))
            for s in (sigma_tool, sigma_probe)
        ]
        return 0.5 * float(np.sum(share[0] + share[1]))

    def residuals(self, x: Array) -> Array:
        """Residuals (r,) of one pair (6,); kept for a ``jacobian`` at the same pair."""
        values = np.asarray(self.batch(x[None])[0], dtype=np.float64)
        self._last = (np.asarray(x, dtype=np.float64).tobytes(), values)
        return values

    def cost(self, x: Array) -> float:
        """0.5 times the sum of squared residuals of one pair (6,)."""
        return 0.5 * float(np.sum(np.square(self.residuals(x))))

    def jacobian(self, x: Array) -> Array:
        """Forward differences of all six parameters in one batch, with the point itself unless just evaluated.

        ``least_squares`` asks for the Jacobian only where it has just evaluated the residuals, so the point's own
        row is taken from ``residuals`` (each pair's row of ``batch`` is computed independently of the others).
        """
        key = np.asarray(x, dtype=np.float64).tobytes()
        if self._last is not None and self._last[0] == key:
            at, moved = self._last[1], self.batch(x + np.diag(self.step))
        else:
            values = self.batch(np.vstack([x, x + np.diag(self.step)]))
            at, moved = values[0], values[1:]
        return np.asarray((moved - at).T / self.step)
