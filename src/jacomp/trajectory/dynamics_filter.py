"""Kajita's dynamics filter: a CoM correction that makes the multibody ZMP follow the planned ZMP.

S. Kajita et al., "Biped walking pattern generation by using preview control of zero-moment
point", ICRA 2003, two-stage preview control (the "dynamics filter"): the first preview controller
plans the CoM on the cart-table model; the ZMP of the whole-body motion realising it, p_multibody,
misses the reference by Δp = p_ref − p_multibody (the cart-table model is not the robot). A second
run of the same preview controller on Δp gives a CoM correction Δc whose cart-table ZMP is Δp;
since the multibody ZMP responds to a small CoM change nearly as the cart-table model does,
c + Δc realised again by the whole-body IK has a multibody ZMP close to p_ref. Kajita applies one
such pass; iterating it removes what the linearisation leaves.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidParameter, ShapeMismatch, UnreachablePlan
from ..models.robot import Robot
from .preview import PreviewController
from .zmp import ZmpResidual, multibody_zmp, zmp_residual

__all__ = ["DEFAULT_ITERATIONS", "FilterResult", "filter_com"]

DEFAULT_ITERATIONS = 2
"""Passes of the filter in `generate_gait`. Measured on 10-step walks of biped17, Talos and the G1
(benchmarks/dynamics_filter.py): two passes take the median residual from 3-10 mm to 0.06-0.55 mm
and the worst down 2.7-5.6 times; a third moves the CoM by less than 0.15 mm more, changes no
replay, and on Talos raises the worst residual (12.9 -> 13.4 mm)."""


class FilterResult(NamedTuple):
    """The filtered motion and the residual before and after each kept pass."""

    q: NDArray[np.float64]
    """Configurations (N, nq) realising ``com``."""
    com: NDArray[np.float64]
    """Corrected horizontal CoM (N, 2), m."""
    residuals: tuple[ZmpResidual, ...]
    """‖p_multibody − p_ref‖ of the input motion, then after each kept pass."""

    @property
    def residual(self) -> ZmpResidual:
        """The residual of the returned motion: median and worst multibody ZMP - plan ZMP, m."""
        return self.residuals[-1]

    @property
    def iterations(self) -> int:
        """Passes kept (fewer than asked when a pass stopped improving the residual)."""
        return len(self.residuals) - 1


def filter_com(
    robot: Robot,
    preview: PreviewController,
    zmp_ref: ArrayLike,
    com: ArrayLike,
    q: ArrayLike,
    *,
    realise: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    iterations: int = DEFAULT_ITERATIONS,
) -> FilterResult:
    """Up to ``iterations`` passes of the dynamics filter on a motion sampled every ``preview.T``.

    ``zmp_ref`` (N, 2) m is the planned ZMP, ``com`` (N, 2) m the horizontal CoM planned for it and
    ``q`` (N, nq) the whole-body motion realising ``com``; ``realise(com)`` returns the motion
    (N, nq) for another CoM (the whole-body IK). Each pass adds the preview controller's answer to
    Δp = p_ref − p_multibody, starting at rest with no correction. A pass is kept only if it lowers
    the mean square residual; the first that does not ends the filter.
    """
    if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 0:
        raise InvalidParameter(f"iterations must be a whole number >= 0, got {iterations!r}")
    p_ref = np.array(zmp_ref, dtype=float)
    c = np.array(com, dtype=float)
    q = np.array(q, dtype=float)
    n = len(p_ref)
    if p_ref.shape != (n, 2) or c.shape != (n, 2) or q.shape != (n, robot.nq):
        raise ShapeMismatch(
            f"expected zmp_ref (N, 2), com (N, 2) and q (N, {robot.nq}) with the same N; got "
            f"{p_ref.shape}, {c.shape} and {q.shape}"
        )
    T = preview.T
    p = multibody_zmp(robot, q, T)
    residuals = [zmp_residual(p, p_ref)]
    mean_square = float(np.mean(np.sum((p - p_ref) ** 2, axis=1)))
    for _ in range(iterations):
        c_new = c + preview.track(p_ref - p, com0=np.zeros(2)).com
        try:
            q_new = realise(c_new)
        except UnreachablePlan:  # the corrected CoM is out of reach: keep the last good pass
            break
        p_new = multibody_zmp(robot, q_new, T)
        mean_square_new = float(np.mean(np.sum((p_new - p_ref) ** 2, axis=1)))
        if mean_square_new >= mean_square:
            break
        c, q, p, mean_square = c_new, q_new, p_new, mean_square_new
        residuals.append(zmp_residual(p, p_ref))
    return FilterResult(q, c, tuple(residuals))
