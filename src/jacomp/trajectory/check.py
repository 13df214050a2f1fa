"""Validation of a precalculated walk: kinematics against its plan, contacts, ZMP, joint limits.

The ZMP is computed from the full multibody model (`multibody_zmp`: Pinocchio's RNEA on the
floating base, the wrench the ground must exert), not from the cart-table model that planned it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import positive
from ..errors import RobotModelError
from ..models.robot import Robot
from ..support import sole_corners, support_margin
from .files import Trajectory
from .footsteps import SIDES
from .zmp import ZmpResidual, multibody_zmp, zmp_residual

__all__ = ["CONTACT_HEIGHT", "DEFAULT_TOLERANCE", "MAX_ZMP_PERIOD", "CheckReport", "check_trajectory"]

DEFAULT_TOLERANCE = 1e-3
"""Kinematic tolerance of `check_trajectory` in m: plan reproduction, sole slide, penetration."""

MAX_ZMP_PERIOD = 0.01
"""Largest sample period (s) at which the multibody ZMP is judged: it needs accelerations, and
central differences of coarser samples give nonsense (hundreds of mm off)."""

CONTACT_HEIGHT = 1e-3
"""A sole lower than this (m) counts as on the ground when the file has no contact plan."""


@dataclass
class CheckReport:
    """Worst values along the trajectory; ``passed`` applies the tolerances."""

    robot: str
    samples: int
    com_error: float | None
    """max ‖CoM(q) - planned CoM‖, m; None (not judged) without ``plan_com_*`` columns."""
    sole_error: float | None
    """max ‖sole(q) - planned sole‖ (position), m; None without ``plan_<side>_sole_*`` columns."""
    slide: float
    """max horizontal displacement of a sole while it is on the ground, m."""
    penetration: float
    """max depth of a sole corner below the ground, m."""
    zmp_margin: float
    """min signed distance of the multibody ZMP to the support polygon's edges, m (< 0: outside)."""
    zmp_margin_time: float
    zmp_residual: ZmpResidual | None
    """Median and worst ‖multibody ZMP − plan_zmp‖, m (None without ``plan_zmp_{x,y}`` columns).
    Informational: a walk whose multibody ZMP stays inside the soles is valid however far it is from
    its plan's ZMP; the dynamics filter of `generate_gait` brings it to a fraction of a mm."""
    limit_violations: list[tuple[str, float, float, float]]
    """(joint, t, value, violated bound), first violation per joint."""
    tolerance: float
    T: float = 0.0
    """Sample period of the trajectory, s: above `MAX_ZMP_PERIOD` the ZMP is not judged."""
    series: dict[str, NDArray[np.float64]] = field(repr=False, default_factory=dict)

    @property
    def zmp_reliable(self) -> bool:
        """Whether the samples are close enough to differentiate twice for the ZMP."""
        return self.T <= MAX_ZMP_PERIOD

    @property
    def passed(self) -> bool:
        """All the judged checks hold (a check without its plan columns is not judged)."""
        return (
            (self.com_error is None or self.com_error <= self.tolerance)
            and (self.sole_error is None or self.sole_error <= self.tolerance)
            and self.slide <= self.tolerance
            and self.penetration <= self.tolerance
            and (not self.zmp_reliable or self.zmp_margin > 0.0)
            and not self.limit_violations
        )

    def _residual_text(self) -> str:
        if self.zmp_residual is None:
            return "no planned ZMP (plan_zmp_x, plan_zmp_y) in the trajectory"
        median, worst = self.zmp_residual
        return f"median {median * 1e3:.2f} mm, worst {worst * 1e3:.1f} mm"

    def lines(self) -> list[str]:
        """One line per check (ok, FAIL or -- when not judged) with its figure, for the terminal."""
        mark = lambda ok: "ok  " if ok else "FAIL"  # noqa: E731
        mm, tol = 1e3, self.tolerance
        skip = "--  "
        not_judged = "not judged, the file has no"
        com = (
            f"{mark(self.com_error <= tol)} CoM reproduces the plan: max error {self.com_error * mm:.4f} mm"
            if self.com_error is not None
            else f"{skip} CoM reproduces the plan: {not_judged} plan_com_x/y/z columns"
        )
        soles = (
            f"{mark(self.sole_error <= tol)} soles reproduce the plan: "
            f"max error {self.sole_error * mm:.4f} mm"
            if self.sole_error is not None
            else f"{skip} soles reproduce the plan: {not_judged} plan_<side>_sole_* columns"
        )
        out = [
            com,
            soles,
            f"{mark(self.slide <= tol)} stance sole slide: max {self.slide * mm:.4f} mm",
            f"{mark(self.penetration <= tol)} ground penetration: max {self.penetration * mm:.4f} mm",
            f"{mark(self.zmp_margin > 0)} multibody ZMP inside the support polygon: worst margin "
            f"{self.zmp_margin * mm:.1f} mm at t = {self.zmp_margin_time:.3f} s"
            if self.zmp_reliable
            else f"{skip} multibody ZMP: not judged, samples every {self.T * 1e3:g} ms are too "
            f"coarse to differentiate twice (at most {MAX_ZMP_PERIOD * 1e3:g} ms; resample the source finer)",
            f"info multibody ZMP follows the plan: {self._residual_text()}",
        ]
        if self.limit_violations:
            for joint, t, value, bound in self.limit_violations:
                out.append(
                    f"FAIL joint limit: {joint} = {value:.4f} rad at t = {t:.3f} s (limit {bound:.4f})"
                )
        else:
            out.append("ok   joint limits respected")
        return out


def check_trajectory(
    robot: Robot, trajectory: Trajectory, *, tolerance: float = DEFAULT_TOLERANCE
) -> CheckReport:
    """Check a walk of a floating-base robot, against its plan columns where it has them (see
    `generate_gait`); without them (a file from another tool: t, base pose, joints) the soles on
    the ground are those lower than `CONTACT_HEIGHT`, and the plan checks are not judged."""
    if not robot.floating_base:
        raise RobotModelError(
            f"{robot.name} has a fixed base; the check is for walks of floating-base robots"
        )
    positive(tolerance, "tolerance (m)")
    plan = dict(trajectory.plan)
    trajectory = trajectory.for_robot(robot)
    q = trajectory.configurations(robot)
    t, T = trajectory.t, trajectory.T
    model, data = robot.model, robot.model.createData()
    sole_ids = {side: robot.frame_id(robot.frame(f"{side}_sole")) for side in SIDES}
    com = np.empty((len(q), 3))
    soles: dict[str, list[pin.SE3]] = {side: [] for side in SIDES}
    for k in range(len(q)):
        com[k] = pin.centerOfMass(model, data, q[k])
        pin.updateFramePlacements(model, data)
        for side in SIDES:
            soles[side].append(data.oMf[sole_ids[side]].copy())
    com_error = sole_error = None
    if {"plan_com_x", "plan_com_y", "plan_com_z"} <= set(plan):
        planned_com = np.column_stack([plan["plan_com_x"], plan["plan_com_y"], plan["plan_com_z"]])
        com_error = float(np.linalg.norm(com - planned_com, axis=1).max())
    slide, penetration = 0.0, 0.0
    contact = {}
    for side in SIDES:
        position = np.array([s.translation for s in soles[side]])
        key = f"plan_{side}_contact"
        contact[side] = plan[key] > 0.5 if key in plan else position[:, 2] < CONTACT_HEIGHT
        if f"plan_{side}_sole_x" in plan:
            planned = np.column_stack([plan[f"plan_{side}_sole_{a}"] for a in "xyz"])
            sole_error = max(sole_error or 0.0, float(np.linalg.norm(position - planned, axis=1).max()))
        landed = None
        for k in range(len(q)):
            if not contact[side][k]:
                landed = None
                continue
            landed = position[k, :2] if landed is None else landed
            slide = max(slide, float(np.linalg.norm(position[k, :2] - landed)))
            lowest = sole_corners(robot, soles[side][k])[:, 2].min()
            penetration = max(penetration, float(-lowest))
    zmp = multibody_zmp(robot, q, T)
    margin = np.empty(len(q))
    for k in range(len(q)):
        margin[k] = support_margin(robot, [soles[s][k] for s in SIDES if contact[s][k]], zmp[k])
    worst = int(np.argmin(margin))
    residual = None
    if {"plan_zmp_x", "plan_zmp_y"} <= set(plan):
        residual = zmp_residual(zmp, np.column_stack([plan["plan_zmp_x"], plan["plan_zmp_y"]]))
    lower = model.lowerPositionLimit[robot.idx_q]
    upper = model.upperPositionLimit[robot.idx_q]
    violations = []
    for j, joint in enumerate(robot.joint_names):
        bad = np.flatnonzero((trajectory.q[:, j] < lower[j]) | (trajectory.q[:, j] > upper[j]))
        if bad.size:
            k = bad[0]
            value = trajectory.q[k, j]
            violations.append(
                (joint, float(t[k]), float(value), float(lower[j] if value < lower[j] else upper[j]))
            )
    return CheckReport(
        robot=robot.name,
        samples=len(q),
        com_error=com_error,
        sole_error=sole_error,
        slide=slide,
        penetration=penetration,
        zmp_margin=float(margin[worst]),
        zmp_margin_time=float(t[worst]),
        zmp_residual=residual,
        limit_violations=violations,
        tolerance=tolerance,
        T=T,
        series={
            "t": t,
            "zmp_x": zmp[:, 0],
            "zmp_y": zmp[:, 1],
            "margin": margin,
            "com_x": com[:, 0],
            "com_y": com[:, 1],
        },
    )
