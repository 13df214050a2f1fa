"""The walking plan that comes with a generated trajectory, as typed arrays.

`jacomp.trajectory.gait.generate_gait` keeps its plan in ``plan_*`` columns (CoM, ZMP, sole
poses, contacts, support); the walking compensator reads them through `WalkPlan`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import TrajectoryFormatError
from ..trajectory.files import Trajectory
from ..trajectory.footsteps import SIDES

__all__ = ["GRAVITY", "WalkPlan"]

GRAVITY = 9.81
"""m/s², for the linear inverted pendulum's ω = sqrt(g / z_c)."""

_NEEDED = (
    "plan_com_x",
    "plan_com_y",
    "plan_com_z",
    "plan_zmp_x",
    "plan_zmp_y",
    "plan_support",
    *(
        f"plan_{side}_{what}"
        for side in SIDES
        for what in ("sole_x", "sole_y", "sole_z", "sole_yaw", "contact")
    ),
)


@dataclass(frozen=True, eq=False)
class WalkPlan:
    """Per-sample plan of a walk (N samples at period ``T``), world frame of the plan."""

    T: float
    com: NDArray[np.float64]
    """Planned CoM (N, 3), m."""
    com_velocity: NDArray[np.float64]
    """Its velocity (N, 3), m/s (central differences)."""
    zmp: NDArray[np.float64]
    """Planned ZMP (N, 2), m."""
    soles: NDArray[np.float64]
    """Planned sole x, y, z, yaw (2, N, 4), rows left, right."""
    contact: NDArray[np.bool_]
    """(2, N): sole on the ground."""
    support: NDArray[np.intp]
    """(N,): 0 left, 1 right, the stance sole (see `jacomp.trajectory.footsteps.PlanSamples`)."""
    omega: float
    """ω = sqrt(g / z_c) of the linear inverted pendulum with the planned CoM height, 1/s."""

    @classmethod
    def of(cls, trajectory: Trajectory) -> WalkPlan:
        """The plan of ``trajectory``; `TrajectoryFormatError` names the missing columns."""
        plan = trajectory.plan
        missing = [c for c in _NEEDED if c not in plan]
        if missing:
            raise TrajectoryFormatError(
                trajectory.metadata.get("source", "<trajectory>"),
                f"walking compensation needs the walking plan; missing columns {', '.join(missing)} "
                "(generate the walk with 'jacomp gait', which keeps them)",
            )
        T = trajectory.T
        com = np.column_stack([plan[f"plan_com_{a}"] for a in "xyz"])
        velocity = np.gradient(com, T, axis=0)
        soles = np.stack(
            [np.column_stack([plan[f"plan_{s}_sole_{a}"] for a in ("x", "y", "z", "yaw")]) for s in SIDES]
        )
        ground = float(np.mean(soles[:, 0, 2]))
        height = float(np.mean(com[:, 2]) - ground)
        support, contact = plan["plan_support"], np.stack([plan[f"plan_{s}_contact"] for s in SIDES])
        source = trajectory.metadata.get("source", "<trajectory>")
        problem = None
        if not height > 0:
            problem = f"the planned CoM is not above the soles (height {height:.3g} m)"
        elif not np.isin(support, (0.0, 1.0)).all():
            problem = "plan_support must be 0 (left) or 1 (right) at every sample"
        elif not np.isin(contact, (0.0, 1.0)).all():
            problem = "plan_left_contact and plan_right_contact must be 0 or 1"
        elif not (contact > 0.5).any(axis=0).all():
            problem = "the plan has samples with no sole on the ground (a walk, not a run, is expected)"
        elif not (contact[np.rint(support).astype(int), np.arange(len(support))] > 0.5).all():
            problem = "the plan's stance sole (plan_support) is off the ground at some samples"
        if problem is not None:
            raise TrajectoryFormatError(source, f"walking plan: {problem}")
        return cls(
            T=T,
            com=com,
            com_velocity=velocity,
            zmp=np.column_stack([plan["plan_zmp_x"], plan["plan_zmp_y"]]),
            soles=soles,
            contact=np.stack([plan[f"plan_{s}_contact"] > 0.5 for s in SIDES]),
            support=np.rint(plan["plan_support"]).astype(np.intp),
            omega=math.sqrt(GRAVITY / height),
        )

    def __len__(self) -> int:
        return len(self.support)

    def dcm(self, k: int) -> NDArray[np.float64]:
        """Planned divergent component of motion ξ = c + ċ / ω (2,), m, at sample k."""
        return self.com[k, :2] + self.com_velocity[k, :2] / self.omega

    def single_support_midpoints(self) -> NDArray[np.intp]:
        """Sample index of the middle of each single-support phase, in order (a phase at either
        end of the walk counts from the first or to the last sample)."""
        both = np.concatenate([[True], self.contact.all(axis=0), [True]])
        starts = np.flatnonzero(both[:-1] & ~both[1:])
        ends = np.flatnonzero(~both[:-1] & both[1:])
        return ((starts + ends - 1) // 2).astype(np.intp)
