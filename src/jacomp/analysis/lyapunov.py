"""Lyapunov analysis of a closed-loop log (Sec. IV-B): V (eq. 8), V̇ (eq. 12), the bound (14).

The assumptions, the three readings of the bound and where the result is not conclusive are in
`jacomp.limiter`. Here the quantities are evaluated on a `jacomp.sim.simulate` log of a
fixed-base robot: q_e = q_d - q_a, q̇_c = q̇_d - q̇_t, M(q_a) from Pinocchio (the controller's
model).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import as_gain
from ..errors import RobotModelError, ShapeMismatch
from ..limiter import BoundForm, velocity_bound
from ..models.robot import Robot
from ..sim.loop import SimulationLog

__all__ = ["LyapunovSeries", "lyapunov_series"]


class LyapunovSeries(NamedTuple):
    """Per sample (N,) or per sample and joint (N, n)."""

    t: NDArray[np.float64]
    V: NDArray[np.float64]
    """V = ½ q̇_aᵀ M q̇_a + ½ q_eᵀ K_P q_e (eq. 8), J."""
    V_dot: NDArray[np.float64]
    """V̇ from the chosen reading (W): eq. (12) as printed for "paper"/"derived", the PD law for "pd"."""
    V_dot_measured: NDArray[np.float64]
    """dV/dt from the V samples (central differences), W: what the plant actually did."""
    bound: NDArray[np.float64]
    """(N, n) per-joint bound of eq. (14) on q̇_c (NaN where none applies), rad/s."""
    violated: NDArray[np.bool_]
    """(N, n) where q̇_c breaks its bound."""
    joint_names: tuple[str, ...]

    def violations(self) -> list[tuple[float, str]]:
        """(t, joint) of every violation, in time order."""
        rows, cols = np.nonzero(self.violated)
        return [(float(self.t[r]), self.joint_names[c]) for r, c in zip(rows, cols)]

    @property
    def violation_fraction(self) -> float:
        """Share of the samples at which at least one joint breaks the bound."""
        return float(self.violated.any(axis=1).mean())


def lyapunov_series(
    robot: Robot, log: SimulationLog, *, K_P: ArrayLike, K_D: ArrayLike, form: BoundForm = "pd"
) -> LyapunovSeries:
    """V, V̇ and the bound of eq. (14) at every sample of a fixed-base closed-loop log."""
    if robot.floating_base:
        raise RobotModelError(
            "the Lyapunov analysis of Sec. IV-B is for fixed-base robots (contacts do work)"
        )
    names = robot.joint_names
    n = len(names)
    k_p, k_d = as_gain(K_P, n, "K_P"), as_gain(K_D, n, "K_D")
    if tuple(log.joint_names) != tuple(names):
        raise ShapeMismatch(f"the log's joints {list(log.joint_names)} are not {robot.name}'s {list(names)}")
    q_a, q_d, v_a, v_d, v_t, t = log.q_a, log.q_d, log.v_a, log.v_d, log.v_t, log.t
    q_e = q_d - q_a
    v_c = v_d - v_t
    data = robot.model.createData()
    kinetic = np.empty(len(t))
    for i, (q, v) in enumerate(zip(q_a, v_a)):
        kinetic[i] = 0.5 * v @ robot.mass_matrix(robot.configuration(q), data) @ v
    V = kinetic + 0.5 * np.einsum("ij,j,ij->i", q_e, k_p, q_e)
    dissipation = np.einsum("ij,j,ij->i", v_a, k_d, v_a)
    if form == "pd":
        V_dot = np.einsum("ij,ij->i", v_t + v_c, k_p * q_e + k_d * v_a) - dissipation
    else:  # eq. (12) as printed
        V_dot = np.einsum("ij,ij->i", v_t - 2 * v_a + v_c, k_p * q_e) - dissipation
    limit = velocity_bound(q_e=q_e, v_a=v_a, v_t=v_t, v_c=v_c, K_P=k_p, K_D=k_d, form=form)
    return LyapunovSeries(
        t=t,
        V=V,
        V_dot=V_dot,
        V_dot_measured=np.gradient(V, t) if len(t) > 1 else np.zeros_like(V),
        bound=limit.bound,
        violated=limit.violated(v_c),
        joint_names=names,
    )
