"""What a Franka reports as its external wrench (``fidelity.WrenchSensing``), from the simulator's exact one.

The estimate (``O_F_ext_hat_K``) comes from measured joint torques through an averaged dynamics model, so beside
white noise it carries an offset from joint friction the model cannot see: smooth in the configuration, partly
present only while a joint moves (friction's sign), of 0.2-0.8 N (franka_ros issue 404); a force change is seen
through each joint torque sensor's own gain error, mapped to the wrist by the arm's Jacobian at that configuration
(``F^ = pinv(J^T) (I + D) J^T F``: the datasheet's relative accuracy, with the lever arms a torque-based estimate
really has, so a force's error in the torques is of a force times the wrist's own dimensions, not of a force times
one metre); the driver low-passes it.
Zeroing in the static window before a contact (the poke detector's) removes the offset there; what moves with the
arm between that window and the contact, the gain error and the noise remain.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from panda_sim_bridge.core.fidelity import WrenchSensing

Array = NDArray[np.float64]
MOTION_SCALE_RAD_S = 0.02  # joint speed (rad/s) at which the moving-friction part is at 76 % (tanh(1))


class FrankaWrench:
    """One arm's wrench estimate: ``measure(true_wrench, q, dq, dt)`` -> reported wrench, (6,) [N; N m], EE frame.

    Every per-arm draw (offset amplitudes, phases, gain error) is made once, at construction, from ``rng``.
    """

    def __init__(self, cfg: WrenchSensing, rng: np.random.Generator, joints: int = 7) -> None:
        self.cfg = cfg
        self.rng = rng
        amp = np.r_[
            np.full(3, rng.uniform(*cfg.bias_force_n)), np.full(3, rng.uniform(*cfg.bias_torque_nm))
        ]  # per run and arm
        # offset(q) = sum_j A[:, j] sin(w q_j + phi_j): each joint's friction seen through its own direction
        directions = rng.normal(size=(6, joints))
        directions /= np.linalg.norm(directions, axis=0, keepdims=True)
        self._static = amp[:, None] * directions / np.sqrt(joints / 2.0)  # about amp in norm over the joints
        self._phase = rng.uniform(0.0, 2.0 * np.pi, joints)
        moving = rng.normal(size=(6, joints))
        moving /= np.linalg.norm(moving, axis=0, keepdims=True)
        self._moving = cfg.motion_bias_fraction * amp[:, None] * moving / np.sqrt(joints)
        self._joint_gain = rng.normal(0.0, cfg.gain_error, joints)  # D: each joint torque sensor's relative error
        self._filtered: Array | None = None

    def offset(self, q: Array, dq: Array) -> Array:
        """The unmodelled-friction offset (6,) at joint positions ``q`` and velocities ``dq`` (rad, rad/s)."""
        q = np.asarray(q, dtype=np.float64)
        static = self._static @ np.sin(self.cfg.bias_joint_rate * q + self._phase)
        return np.asarray(static + self._moving @ np.tanh(np.asarray(dq) / MOTION_SCALE_RAD_S), dtype=np.float64)

    def gain_error(self, jacobian_ee: Array) -> Array:
        """(6, 6) error of a wrench change at a configuration: ``pinv(J^T) D J^T``, ``J`` (6, 7) in the EE frame."""
        jt = np.asarray(jacobian_ee, dtype=np.float64).T
        return np.asarray(np.linalg.pinv(jt) @ (self._joint_gain[:, None] * jt), dtype=np.float64)

    @property
    def uses_jacobian(self) -> bool:
        """Whether ``measure`` needs the arm's Jacobian (only for the gain error, off at its default of 0)."""
        return self.cfg.gain_error > 0

    def measure(self, true_wrench: Array, q: Array, dq: Array, dt_s: float, jacobian_ee: Array | None) -> Array:
        """The reported wrench at this sample (``dt_s`` since the previous one, for the low-pass).

        ``jacobian_ee``: the arm's geometric Jacobian (6, 7) at ``q``, linear rows first, in the EE frame at its
        origin; needed where ``uses_jacobian`` (None else: no gain error, which is then zero).
        """
        c = self.cfg
        w = np.asarray(true_wrench, dtype=np.float64)
        raw = w + self.offset(q, dq)
        if self.uses_jacobian:
            if jacobian_ee is None:
                raise ValueError("a gain error needs the arm's Jacobian")
            raw = raw + self.gain_error(jacobian_ee) @ w
        if self._filtered is None:
            self._filtered = raw
        else:  # first-order low-pass, libfranka's franka::lowpassFilter form
            gain = dt_s / (dt_s + 1.0 / (2.0 * np.pi * c.cutoff_hz))
            self._filtered = self._filtered + gain * (raw - self._filtered)
        # the datasheet's noise is of the reported value: added after the filter, not thinned by it
        noise = np.r_[self.rng.normal(0.0, c.noise_force_n, 3), self.rng.normal(0.0, c.noise_torque_nm, 3)]
        return np.asarray(self._filtered + noise, dtype=np.float64)
