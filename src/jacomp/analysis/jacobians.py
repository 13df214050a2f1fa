"""Stacked Jacobians along a trajectory, for the analyses of Sec. IV–V.

Task sets are written as text, ``"com:xy,swing_sole:xyz"``: items ``NAME:AXES`` where NAME is
``com``, a frame role of the robot's description (``left_sole``, ``right_sole``...), a frame
name, or ``swing_sole`` (the sole that is not the support at that sample), and AXES is a
selection of x, y, z. ``NAME:AXES/ANGULAR`` adds orientation rows (``left_sole:xyz/xyz``).

For a floating-base robot the Jacobians act through the joints with the support sole held
(see `jacomp.stack`). The support along a walk is the file's ``plan_support`` column when it
has one: the stance foot in single support and, in double support, the foot that was the stance
foot before (it stays the support until the other foot has carried the robot through its own
single support). Without a plan, the support is the lower sole, with 1 mm hysteresis.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import parse_axes
from ..errors import InvalidTaskSet, RobotModelError
from ..models.robot import Robot
from ..stack import TaskStack
from ..tasks import ComTask, Constraint, FrameTask, Task
from ..trajectory.files import Trajectory
from ..trajectory.footsteps import SIDES

__all__ = ["SUPPORT_HYSTERESIS", "jacobians_along", "parse_task_set", "support_sequence", "tasks_from_spec"]

SUPPORT_HYSTERESIS = 1e-3
"""Without a plan, the support changes when the other sole is this much lower (m)."""


def parse_task_set(text: str) -> tuple[tuple[str, str, str], ...]:
    """``"com:xy,swing_sole:xyz/z"`` -> ((name, axes, angular_axes), ...); checks the axes."""
    items = []
    for item in filter(None, (part.strip() for part in text.split(","))):
        name, sep, axes = item.partition(":")
        if not sep or not name:
            raise InvalidTaskSet(f"task {item!r}: expected NAME:AXES such as 'com:xy' or 'swing_sole:xyz'")
        linear, _, angular = axes.partition("/")
        parse_axes(linear, f"{name}: axes", allow_empty=bool(angular))
        parse_axes(angular, f"{name}: angular axes", allow_empty=True)
        items.append((name, linear, angular))
    if not items:
        raise InvalidTaskSet(f"empty task set {text!r}")
    return tuple(items)


def tasks_from_spec(robot: Robot, spec: str, *, swing: str | None = None) -> list[Task]:
    """Task objects for a task-set text such as ``"hip:xy"``; ``swing`` names the swing sole frame."""
    return _tasks(robot, parse_task_set(spec), swing)


def _tasks(robot: Robot, items: Sequence[tuple[str, str, str]], swing: str | None) -> list[Task]:
    tasks: list[Task] = []
    for name, axes, angular in items:
        if name == "com":
            tasks.append(ComTask(robot, axes=axes))
            continue
        if name == "swing_sole":
            if swing is None:
                raise RobotModelError(
                    "swing_sole needs a floating-base robot with left_sole and right_sole roles"
                )
            name = swing
        frame = robot.frames.get(name, name)
        tasks.append(FrameTask(robot, frame, axes=axes, angular_axes=angular))
    return tasks


def support_sequence(robot: Robot, trajectory: Trajectory) -> NDArray[np.int8]:
    """Support sole per sample, 0 = left and 1 = right (see the module docstring)."""
    if "plan_support" in trajectory.plan:
        return np.rint(trajectory.plan["plan_support"]).astype(np.int8)
    q = trajectory.for_robot(robot).configurations(robot)
    model, data = robot.model, robot.model.createData()
    ids = [robot.frame_id(robot.frame(f"{side}_sole")) for side in SIDES]
    support = np.empty(len(q), dtype=np.int8)
    current = 0
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, qi)
        heights = [data.oMf[f].translation[2] for f in ids]
        if heights[1 - current] < heights[current] - SUPPORT_HYSTERESIS:
            current = 1 - current
        support[i] = current
    return support


def jacobians_along(
    robot: Robot,
    trajectory: Trajectory,
    task_set: str,
    *,
    constraints: str = "",
    support: NDArray[np.int8] | None = None,
) -> NDArray[np.float64]:
    """Stacked joint-space Jacobians [J_t; J_c](q_traj(t)) (N, m, n) along a trajectory.

    ``constraints`` is a task set too (held points, J_c q̇ = 0), stacked below the tasks.
    """
    items = parse_task_set(task_set)
    held = parse_task_set(constraints) if constraints.strip() else ()
    trajectory = trajectory.for_robot(robot)
    q = trajectory.configurations(robot)

    def stack(swing: str | None, support_frame: str | None) -> TaskStack:
        return TaskStack(
            robot,
            _tasks(robot, items, swing),
            [Constraint(task) for task in _tasks(robot, held, swing)],
            support=support_frame,
        )

    if not robot.floating_base:
        fixed = stack(None, None)
        return np.array([fixed.jacobian(qi) for qi in q])
    soles = [robot.frame(f"{side}_sole") for side in SIDES]
    support = support_sequence(robot, trajectory) if support is None else support
    stacks = [stack(soles[1 - s], soles[s]) for s in (0, 1)]
    m = stacks[0].m
    out = np.empty((len(q), m, robot.n_joints))
    for i, qi in enumerate(q):
        out[i] = stacks[support[i]].jacobian(qi)
    return out
