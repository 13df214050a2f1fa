"""The analyses of Sec. IV–V along a trajectory, as one result: Figs. 6–10 and the k rule."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..damping import ManipulabilityDamping, SelectivelyDampedLS, SigmaMinDamping
from ..errors import InvalidTaskSet
from ..inverses import Inverse, SRInverse
from ..models.robot import Robot
from ..trajectory.files import Trajectory
from . import conditioning as cond
from .jacobians import jacobians_along, support_sequence

__all__ = [
    "DEFAULT_K_VALUES",
    "DEFAULT_TASK_SETS",
    "DEMAND_SPEED",
    "DampingComparison",
    "TrajectoryAnalysis",
    "WorstInstant",
    "analyze_trajectory",
    "compare_damping",
    "default_policies",
]

DEFAULT_TASK_SETS = ("com:xy,swing_sole:xyz", "com:xy")
"""Task sets analysed by default (a biped): the primary stack, and the CoM alone for Fig. 7."""

DEFAULT_K_VALUES = (0.0, 1e-6, 1e-5, 1e-4, 1e-3)
"""SR weightings compared by default (the paper's Figs. 9–10 and its choice 1e-4)."""

DEMAND_SPEED = 0.1
"""Task speed of the test demand used to compare damping policies, m/s (a brisk CoM shift)."""

POLICY_QUANTILE = 25.0
"""The adaptive policies damp on the worst quarter of the trajectory: their thresholds are this
percentile of manipulability (Nakamura) or σ_m (Chiaverini) along it."""


class DampingComparison(NamedTuple):
    """A policy's response to a task-velocity demand along the weakest direction u_m of J.

    ``gain`` = ‖q̇‖ / ‖ẋ‖ (rad per m: robustness, lower is safer), ``error`` = ‖J q̇ - ẋ‖ / ‖ẋ‖
    (the share of the demand not realised: accuracy), ``k`` the damping used (NaN for SDLS).
    """

    gain: NDArray[np.float64]
    error: NDArray[np.float64]
    k: NDArray[np.float64]


@dataclass(frozen=True)
class WorstInstant:
    """A sample where κ peaks, with the joints that dominate the weakest direction of J."""

    index: int
    t: float
    kappa: float
    sigma_min: float
    joints: list[tuple[str, float]]


@dataclass
class TrajectoryAnalysis:
    """Series along the trajectory for the primary task set (first) and the others (Fig. 7)."""

    robot: str
    trajectory: str
    t: NDArray[np.float64]
    T: float
    """Sample period of the trajectory, s."""
    task_sets: tuple[str, ...]
    constraints: str
    rows: int
    """m of the primary stack."""
    series: dict[str, NDArray[np.float64]]
    """Named (N,) series: sigma_1, sigma_m (of J^#), kappa, kappa[<set>], delta, kappa_sr[k], gamma[k]."""
    k_values: tuple[float, ...]
    recommendation: cond.KRecommendation
    worst: list[WorstInstant]
    support: NDArray[np.int8] | None = None
    damping: dict[str, DampingComparison] = field(default_factory=dict)
    """Damping policies on the same trajectory (`compare_damping`), by name."""


def default_policies(series: cond.JacobianSeries, k: float, k_max: float, T: float) -> dict[str, Inverse]:
    """Fixed k, Nakamura, Chiaverini and Buss & Kim, with thresholds from this trajectory."""
    manipulability = np.prod(series.sigma, axis=1)
    k_max = k_max if k_max > 0 else 1e-3
    return {
        f"fixed k = {k:g}": SRInverse(k),
        "manipulability (Nakamura)": ManipulabilityDamping(
            w0=float(np.percentile(manipulability, POLICY_QUANTILE)), k0=k_max
        ),
        "σ_min (Chiaverini)": SigmaMinDamping(
            epsilon=float(np.percentile(series.sigma[:, -1], POLICY_QUANTILE)), k_max=k_max
        ),
        "SDLS (Buss & Kim)": SelectivelyDampedLS(T=T),
    }


def compare_damping(
    J: NDArray[np.float64],
    series: cond.JacobianSeries,
    policies: Mapping[str, Inverse],
    *,
    speed: float = DEMAND_SPEED,
) -> dict[str, DampingComparison]:
    """Each policy's gain and error for the demand ẋ = speed · u_m(t), the weakest task direction.

    For an SR-inverse with weight k (fixed or from the singular values) J^* u_m = v_m σ_m / (σ_m² + k),
    so gain and error follow from the SVD, vectorised; other policies (SDLS) are solved per sample.
    """
    demand = speed * series.U[:, :, -1]  # (N, m)
    sigma_min = series.sigma[:, -1]
    results = {}
    for name, policy in policies.items():
        if isinstance(policy, SRInverse) or hasattr(policy, "damping_from_sigma"):
            k = (
                np.full(len(J), policy.k)
                if isinstance(policy, SRInverse)
                else policy.damping_from_sigma(series.sigma)
            )
            with np.errstate(divide="ignore", invalid="ignore"):
                results[name] = DampingComparison(sigma_min / (sigma_min**2 + k), k / (sigma_min**2 + k), k)
            continue
        gain, error, used = (np.empty(len(J)) for _ in range(3))
        for i, (Ji, xdot) in enumerate(zip(J, demand)):
            solution = policy.solve(Ji, xdot)
            gain[i] = np.linalg.norm(solution.v) / speed
            error[i] = np.linalg.norm(Ji @ solution.v - xdot) / speed
            used[i] = solution.k
        results[name] = DampingComparison(gain, error, used)
    return results


def analyze_trajectory(
    robot: Robot,
    trajectory: Trajectory,
    *,
    task_sets: Sequence[str] = DEFAULT_TASK_SETS,
    constraints: str = "",
    k_values: Sequence[float] = DEFAULT_K_VALUES,
    gamma_budget: float = cond.DEFAULT_GAMMA_BUDGET,
    percentile: float = cond.DEFAULT_PERCENTILE,
    name: str = "",
    damping: bool = True,
    on_progress: Callable[[int, int], None] | None = None,
) -> TrajectoryAnalysis:
    """σ_1, σ_m, κ of J^# (eqs. 3–5), κ per task set (Fig. 7), Δ (eq. 6), κ(J^*) and Γ per k
    (eq. 16–17, Figs. 9–10) and the recommended k, at every sample of ``trajectory``.

    The Jacobians are computed per sample with Pinocchio; everything after that is vectorised.
    For a floating base, the support sole follows `support_sequence`. With ``damping``, the
    `default_policies` are compared on the primary task set (`compare_damping`).
    """
    if not task_sets:
        raise InvalidTaskSet("give at least one task set, e.g. 'com:xy,swing_sole:xyz'")
    k_values = tuple(dict.fromkeys(float(k) for k in k_values))  # series are keyed by k
    trajectory = trajectory.for_robot(robot)
    support = support_sequence(robot, trajectory) if robot.floating_base else None
    series: dict[str, NDArray[np.float64]] = {}
    stacks = []  # (J, its decomposition) per task set; the first is the primary one
    for i, task_set in enumerate(task_sets):
        J = jacobians_along(robot, trajectory, task_set, constraints=constraints, support=support)
        stacks.append((J, cond.decompose(J)))
        series[f"kappa[{task_set}]"] = cond.condition(stacks[-1][1])
        if on_progress is not None:
            on_progress(i + 1, len(task_sets))
    primary_J, primary = stacks[0]
    rows = primary_J.shape[1]
    pinv_sigma = cond.pinv_singular_values(primary)
    series["sigma_1"] = pinv_sigma[:, 0]
    series["sigma_m"] = pinv_sigma[:, -1]
    series["kappa"] = series[f"kappa[{task_sets[0]}]"]
    series["delta"] = cond.difference_measure(primary)
    for k in k_values:
        series[f"kappa_sr[{k:g}]"] = cond.sr_condition(primary, k)
        series[f"gamma[{k:g}]"] = cond.sr_error_measure(primary, k)
    recommendation = cond.recommend_k(primary, k_values, gamma_budget=gamma_budget, percentile=percentile)
    t = trajectory.t
    worst = []
    for index in cond.worst_instants(series["kappa"], t):
        worst.append(
            WorstInstant(
                index=index,
                t=float(t[index]),
                kappa=float(series["kappa"][index]),
                sigma_min=float(primary.sigma[index, -1]),
                joints=cond.weakest_direction_joints(primary, index, robot.joint_names),
            )
        )
    policies = default_policies(primary, recommendation.k, max(k_values), trajectory.T)
    compared = compare_damping(primary_J, primary, policies) if damping else {}
    return TrajectoryAnalysis(
        robot=robot.name,
        trajectory=name,
        t=t,
        T=trajectory.T,
        task_sets=tuple(task_sets),
        constraints=constraints,
        rows=rows,
        series=series,
        k_values=tuple(float(k) for k in k_values),
        recommendation=recommendation,
        worst=worst,
        support=support,
        damping=compared,
    )
