"""Pictures of a walk: footprints, ZMP and CoM seen from above; joint trajectories."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from ..atomic import save_figure
from ..models.robot import Robot
from ..support import sole_corners
from .files import Trajectory
from .footsteps import SIDES
from .gait import plan_of

__all__ = ["draw_footprint", "planned_footprints", "plot_footprints", "plot_joints"]


def planned_footprints(trajectory: Trajectory, side: str) -> list[tuple[float, float, float]]:
    """Sole poses (x, y, yaw) of ``side`` at each touchdown, from the plan columns."""
    plan = trajectory.plan
    contact = plan[f"plan_{side}_contact"] > 0.5
    starts = np.flatnonzero(contact & ~np.r_[False, contact[:-1]])
    return [
        (plan[f"plan_{side}_sole_x"][k], plan[f"plan_{side}_sole_y"][k], plan[f"plan_{side}_sole_yaw"][k])
        for k in starts
    ]


def draw_footprint(ax: Axes, robot: Robot, x: float, y: float, yaw: float, **style: Any) -> None:
    """The sole rectangle of ``robot`` at (x, y, yaw) on the floor, seen from above."""
    corners = sole_corners(robot, pin.SE3(pin.rpy.rpyToMatrix(0, 0, yaw), np.array([x, y, 0.0])))
    ax.add_patch(Polygon(corners[[0, 1, 3, 2], :2], closed=True, **style))


def plot_footprints(
    robot: Robot, trajectory: Trajectory, path: str | Path, *, zmp: np.ndarray | None = None, title: str = ""
) -> Path:
    """Top view: footprints, planned ZMP and CoM; optionally a measured ZMP (N, 2)."""
    plan = plan_of(trajectory)
    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.add_subplot()
    colors = {"left": "tab:blue", "right": "tab:red"}
    for side in SIDES:
        for i, pose in enumerate(planned_footprints(trajectory, side)):
            label = f"{side} sole" if i == 0 else None
            draw_footprint(
                ax, robot, *pose, fc=colors[side], alpha=0.25, ec=colors[side], lw=1.0, label=label
            )
    ax.plot(plan["plan_zmp_x"], plan["plan_zmp_y"], color="k", lw=1.2, label="planned ZMP")
    ax.plot(plan["plan_com_x"], plan["plan_com_y"], color="tab:green", lw=1.5, label="planned CoM")
    if zmp is not None:
        ax.plot(zmp[:, 0], zmp[:, 1], color="tab:orange", lw=0.8, alpha=0.8, label="ZMP (multibody)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or f"{robot.name}: footprints, ZMP and CoM (top view)", fontsize=10)
    path = Path(path)
    save_figure(fig, path, dpi=110)
    return path


def plot_joints(trajectory: Trajectory, path: str | Path, *, title: str = "") -> Path:
    """Joint angles over time, one panel per group of joints (legs, others)."""
    names = trajectory.joint_names
    groups = {
        "left leg": [
            i
            for i, n in enumerate(names)
            if n.startswith(("left_hip", "left_knee", "left_ankle", "leg_left"))
        ],
        "right leg": [
            i
            for i, n in enumerate(names)
            if n.startswith(("right_hip", "right_knee", "right_ankle", "leg_right"))
        ],
    }
    used = {i for g in groups.values() for i in g}
    groups["upper body"] = [i for i in range(len(names)) if i not in used]
    groups = {k: v for k, v in groups.items() if v}
    fig = Figure(figsize=(10, 2.6 * len(groups)), layout="constrained")
    axes = fig.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (group, indices) in zip(axes, groups.items()):
        for i in indices:
            ax.plot(trajectory.t, trajectory.q[:, i], lw=1, label=names[i])
        ax.set_ylabel(f"{group} [rad]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=4, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title or "joint trajectories", fontsize=10)
    path = Path(path)
    save_figure(fig, path, dpi=100)
    return path
