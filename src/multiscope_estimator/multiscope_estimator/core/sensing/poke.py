"""``Poke``: one poke as the estimator sees it, the record poke detection produces and the filter consumes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Poke:
    """One poke as the estimator sees it; index 0 is the tool arm, 1 the probe arm.

    Attributes:
        w_T_ee: (2, 4, 4) world from each arm's EE frame during contact (forward kinematics and base poses).
        wrench_ee: (2, 6) zeroed external wrench on each held object about its EE origin, EE axes, [N; N m].
        wrench_cov: (2, 6, 6) Sigma_m of each wrench (static pre-contact window).
        stamp_ns: measurement time of the poke (end of contact), int ns.

    """

    w_T_ee: Array
    wrench_ee: Array
    wrench_cov: Array
    stamp_ns: int = 0

    def __post_init__(self) -> None:
        if self.w_T_ee.shape != (2, 4, 4) or self.wrench_ee.shape != (2, 6) or self.wrench_cov.shape != (2, 6, 6):
            raise ValueError("Poke needs w_T_ee (2, 4, 4), wrench_ee (2, 6), wrench_cov (2, 6, 6)")
        if not (np.isfinite(self.w_T_ee).all() and np.isfinite(self.wrench_ee).all()):
            raise ValueError("Poke contains NaN or Inf")
