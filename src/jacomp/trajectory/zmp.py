"""The ZMP of the full multibody model along a sampled motion, and its distance to a planned ZMP.

The ZMP is the point of the ground z = 0 about which the ground wrench that the motion needs has
no horizontal moment (Vukobratović); here that wrench comes from Pinocchio's RNEA on the floating
base, not from the cart-table model a planner uses.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ..errors import RobotModelError, ShapeMismatch
from ..models.robot import FLOATING_BASE_NQ, Robot

__all__ = ["ZmpResidual", "multibody_zmp", "zmp_residual"]


class ZmpResidual(NamedTuple):
    """How far the multibody ZMP is from the planned ZMP, ‖p_multibody − p_plan‖ over the samples, m."""

    median: float
    worst: float

    def metadata_value(self) -> str:
        """The text of the trajectory metadata key ``zmp_residual``: ``median=<m> worst=<m>``."""
        return f"median={self.median:.6g} worst={self.worst:.6g}"


def _accelerations(robot: Robot, q: NDArray[np.float64], T: float) -> tuple[NDArray, NDArray]:
    """Central differences on the configuration manifold: v (N, nv), a (N, nv)."""
    model = robot.model
    n = len(q)
    steps = np.array([pin.difference(model, q[k], q[k + 1]) for k in range(n - 1)]) / T  # (N-1, nv)
    v = np.zeros((n, model.nv))
    a = np.zeros((n, model.nv))
    v[1:-1] = 0.5 * (steps[:-1] + steps[1:])
    v[0], v[-1] = steps[0], steps[-1]
    a[1:-1] = (steps[1:] - steps[:-1]) / T
    return v, a


def multibody_zmp(robot: Robot, q: NDArray[np.float64], T: float) -> NDArray[np.float64]:
    """ZMP on the ground z = 0 from RNEA of the floating-base model, (N, 2) m.

    ``q`` (N, nq) are configurations sampled every ``T`` s. τ_base = RNEA(q, v, a)[:6] is the
    wrench the ground must apply, in the base frame; moved to the world origin it gives (f, n),
    and the ZMP is (-n_y / f_z, n_x / f_z).
    """
    if not robot.floating_base:
        raise RobotModelError("the multibody ZMP needs a floating-base robot")
    model, data = robot.model, robot.model.createData()
    v, a = _accelerations(robot, q, T)
    zmp = np.empty((len(q), 2))
    for k in range(len(q)):
        tau = pin.rnea(model, data, q[k], v[k], a[k])
        wrench = pin.XYZQUATToSE3(q[k, :FLOATING_BASE_NQ]).act(pin.Force(tau[:6]))
        f, n = wrench.linear, wrench.angular
        zmp[k] = (-n[1] / f[2], n[0] / f[2])
    return zmp


def zmp_residual(zmp: ArrayLike, zmp_plan: ArrayLike) -> ZmpResidual:
    """Median and worst ‖zmp − zmp_plan‖ (m) over the samples of two (N, 2) ZMP series."""
    p, p_plan = np.asarray(zmp, dtype=float), np.asarray(zmp_plan, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape != p_plan.shape or len(p) == 0:
        raise ShapeMismatch(
            f"zmp_plan: expected the shape of zmp, (N, 2) with N >= 1; got {p.shape} and {p_plan.shape}"
        )
    distance = np.linalg.norm(p - p_plan, axis=1)
    return ZmpResidual(float(np.median(distance)), float(distance.max()))
