"""The stack: concatenated Jacobian [J_t; J_c] and right-hand side [ẋ_c; c] (Sec. II).

For a floating-base robot the base is not commanded: a *support* frame (the stance sole) is
held by the ground, and its 6-D constraint S_b v_b + S_j q̇ = 0 is eliminated,
v_b = -S_b^-1 S_j q̇. The stacked Jacobian then acts through the joints only,
J = J_j - J_b S_b^-1 S_j (m, n): the paper's J in R^{m x n} with n actuated joints.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from functools import reduce
from typing import Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ._validation import as_vector
from .errors import InvalidTaskSet, RobotModelError
from .models.robot import FLOATING_BASE_NV, Robot
from .state import Kinematics, RobotState
from .tasks import Constraint, Task
from .tasks.task import Writer

__all__ = ["Stack", "TaskStack"]


class Stack(Protocol):
    """The hot step's contract, all the compensator's step reads from its stack: `update` at the
    measured state, then J (m, n), rhs (m,) and x_err (m_t,) (a C++ core implements the same)."""

    @property
    def J(self) -> NDArray[np.float64]:
        """The stacked joint-space Jacobian [J_t; J_c] (m, n) at the last update."""
        ...

    @property
    def rhs(self) -> NDArray[np.float64]:
        """The right-hand side [ẋ_c; c] (m,) at the last update."""
        ...

    @property
    def x_err(self) -> NDArray[np.float64]:
        """The task errors Δx_c (m_t,) at the last update."""
        ...

    def update(self, q_a: NDArray[np.float64], v_a: NDArray[np.float64]) -> None:
        """Run the kinematics at the measured state (q_a (nq,), q̇_a (nv,)) and fill J, rhs, x_err."""
        ...


def _read_only(array: NDArray[np.float64]) -> NDArray[np.float64]:
    """A read-only view of ``array``, which its owner keeps updating in place."""
    view = array.view()
    view.flags.writeable = False
    return view


class TaskStack:
    """Assembles tasks and constraints of one robot into J (m, n) and rhs (m,), m = m_t + m_c.

    `update` runs the kinematics the tasks declared at the measured state (q_a, v_a), held by
    ``state`` (`jacomp.state.RobotState`), and the tasks' writers fill, in place: ``J`` (m, n)
    joint-space Jacobian, ``rhs`` [ẋ_c; c], ``x_err`` Δx_c (m_t,) and ``J_full`` (m, nv) in
    Pinocchio's velocity space. These are read-only views of the stack's buffers.
    """

    def __init__(
        self,
        robot: Robot,
        tasks: Sequence[Task],
        constraints: Sequence[Constraint] = (),
        *,
        support: str | None = None,
    ) -> None:
        tasks, constraints = tuple(tasks), tuple(constraints)
        if not tasks:
            raise InvalidTaskSet("a stack needs at least one task")
        for item in (*tasks, *(c.task for c in constraints)):
            if not isinstance(item, Task):
                raise InvalidTaskSet(f"expected Task or Constraint objects, got {item!r}")
            if item.robot is not robot:
                raise InvalidTaskSet(f"{item!r} was made for robot {item.robot.name!r}, not this one")
        self.robot = robot
        self.tasks = tasks
        self.constraints = constraints
        self.m_t = sum(t.dim for t in tasks)
        self.m_c = sum(c.dim for c in constraints)
        self.m = self.m_t + self.m_c
        if self.m > robot.n_joints:
            raise InvalidTaskSet(
                f"{self.m} task and constraint rows exceed the {robot.n_joints} joints of "
                f"{robot.name}; the method needs m <= n (Sec. II)"
            )
        items: tuple[Task | Constraint, ...] = (*tasks, *constraints)
        needs = reduce(Kinematics.union, (item.kinematics for item in items))
        self.state = RobotState(robot, needs)
        """The measured state and the kinematics at it, read by the tasks' writers."""
        self.labels = tuple(label for t in tasks for label in t.labels)
        self.constraint_labels = tuple(label for c in constraints for label in c.labels)
        bounds = np.cumsum([0, *(t.dim for t in tasks), *(c.dim for c in constraints)])
        self._slices = [slice(a, b) for a, b in itertools.pairwise(bounds)]
        self.gain_p = _read_only(np.concatenate([t.gain_p for t in tasks]))
        """Γ_P of the task rows (m_t,), 1/s."""
        self.gain_d = _read_only(np.concatenate([t.gain_d for t in tasks]))
        """Γ_D of the task rows (m_t,), dimensionless."""
        self._damped = bool(self.gain_d.any())
        self._J_full = np.zeros((self.m, robot.nv))
        self._J = np.zeros((self.m, robot.n_joints)) if robot.floating_base else self._J_full
        self._rhs = np.zeros(self.m)
        # [Δx_c; ẋ_d; ẋ_a] in one buffer, so that rhs_t = [Γ_P Γ_D -Γ_D] [Δx_c; ẋ_d; ẋ_a] is one product
        self._task_state = np.zeros(3 * self.m_t)
        self._x_err, self._xdot_d, self._xdot_a = self._task_state.reshape(3, self.m_t)
        self._gains = np.hstack([np.diag(self.gain_p), np.diag(self.gain_d), -np.diag(self.gain_d)])
        self._J_t = self._J_full[: self.m_t]  # views, cheaper than slicing at each update
        self._rhs_t = self._rhs[: self.m_t]
        self._views = {
            name: _read_only(array)
            for name, array in (
                ("J", self._J),
                ("J_full", self._J_full),
                ("rhs", self._rhs),
                ("x_err", self._x_err),
                ("xdot_d", self._xdot_d),
            )
        }
        self._writers = self._bind_writers()
        if robot.floating_base:  # v = P q̇ (nv, n), P = [-S_b^-1 S_j; I]; its top rows vary
            n, nb = robot.n_joints, FLOATING_BASE_NV
            self._velocity_map = np.vstack([np.zeros((nb, n)), np.eye(n)])
            self._base_velocity_map = self._velocity_map[:nb]
            # views into data, updated in place by the kinematics
            self._base_placement = self.state.data.oMi[1]
            self._joint_jacobians = self.state.data.J[:, nb:]  # (6, n) WORLD
        self.targets_ready = False
        self._support: str | None = None
        self.set_support(support)

    @property
    def J(self) -> NDArray[np.float64]:
        """The stacked joint-space Jacobian [J_t; J_c] (m, n) at the last update (read-only)."""
        return self._views["J"]

    @property
    def J_full(self) -> NDArray[np.float64]:
        """The stacked Jacobian (m, nv) in Pinocchio's velocity space, before the base is
        eliminated (read-only)."""
        return self._views["J_full"]

    @property
    def rhs(self) -> NDArray[np.float64]:
        """[Γ_P Δx_c + Γ_D (ẋ_d - ẋ_a); c] (m,) at the last update (read-only)."""
        return self._views["rhs"]

    @property
    def x_err(self) -> NDArray[np.float64]:
        """Task errors Δx_c = x_d - x_a (m_t,) at the last update, in the order of ``labels``."""
        return self._views["x_err"]

    @property
    def xdot_d(self) -> NDArray[np.float64]:
        """Target task velocities ẋ_d (m_t,) at the last update (zero without Γ_D)."""
        return self._views["xdot_d"]

    @property
    def data(self) -> pin.Data:
        """The Pinocchio data of ``state``, on which the kinematics ran at the last update."""
        return self.state.data

    @property
    def support(self) -> str | None:
        """The support frame held by the ground (floating base), or None."""
        return self._support

    def _bind_writers(self) -> list[Writer]:
        """The tasks' and constraints' writers, bound once to the state's data and to their rows."""
        data, slices = self.state.data, self._slices
        writers: list[Writer] = []
        for task, rows in zip(self.tasks, slices):
            velocity = self._xdot_d[rows] if self._damped else None
            writers += task.writers(
                data, jacobian=self._J_full[rows], error=self._x_err[rows], velocity=velocity
            )
        for constraint, rows in zip(self.constraints, slices[len(self.tasks) :]):
            writers += constraint.writers(data, jacobian=self._J_full[rows], rhs=self._rhs[rows])
        return writers

    def set_support(self, frame: str | None) -> None:
        """Choose the support frame (floating base only), e.g. the stance sole."""
        if not self.robot.floating_base:
            if frame is not None:
                raise RobotModelError(f"{self.robot.name} has a fixed base; it takes no support frame")
            return
        if frame is None:
            raise RobotModelError(
                f"{self.robot.name} has a floating base: name the support frame held by the ground "
                f"(e.g. support={next(iter(self.robot.frames.values()), 'left_sole')!r})"
            )
        support_id = self.robot.frame_id(frame)
        model = self.robot.model
        # -1 on the joints that move the support frame (those supporting its joint), 0 elsewhere
        columns = np.zeros(self.robot.n_joints)
        for joint_id in model.supports[model.frames[support_id].parentJoint]:
            if joint_id > 1:  # not the universe nor the free-flyer
                start = model.joints[joint_id].idx_v - FLOATING_BASE_NV
                columns[start : start + model.joints[joint_id].nv] = -1.0
        self._support_columns, self._support = columns, frame

    def kinematics(self, q: NDArray[np.float64]) -> pin.Data:
        """Run what the tasks declared at configuration q (nq,): joint Jacobians, frames, CoM."""
        return self.state.update(q)

    def capture_targets(self) -> None:
        """Tasks without a user target hold their current value (call after `kinematics`)."""
        for task in self.tasks:
            if not task.has_target:
                task.capture_target(self.state.data)
        self.targets_ready = True

    def release_targets(self) -> None:
        """Tasks holding a captured value capture it again at the next `update`."""
        for task in self.tasks:
            task.release_target()
        self.targets_ready = False

    def update(self, q_a: NDArray[np.float64], v_a: NDArray[np.float64]) -> None:
        """Fill J, rhs = [Γ_P Δx_c + Γ_D (ẋ_d - ẋ_a); c] and x_err at the measured state."""
        self.state.update(q_a, v_a)
        if not self.targets_ready:
            self.capture_targets()
        for write in self._writers:
            write()
        if self._damped:  # Γ_P Δx_c + Γ_D (ẋ_d - ẋ_a), with ẋ_a = J(q_a) q̇_a
            self._J_t.dot(self.state.v, self._xdot_a)  # ndarray.dot: cheaper than np.dot
            self._gains.dot(self._task_state, self._rhs_t)
        else:
            np.multiply(self.gain_p, self._x_err, out=self._rhs_t)
        if self.robot.floating_base:
            self._eliminate_base()

    def _eliminate_base(self) -> None:
        """J = J_j - J_b S_b^-1 S_j with the support frame's WORLD Jacobian S = [S_b S_j].

        For a free-flyer S_b is the adjoint of oMb, so S_b^-1 = Ad(bMo): no solve is needed
        (the same as Ad(bMf) S_j with the LOCAL Jacobian, which is Ad(fMo) S). S is Pinocchio's
        data.J on the columns of the joints supporting the frame, zero elsewhere, so no frame
        Jacobian is fetched. J = J_full P with P = [-S_b^-1 S_j; I]: one product, no subtraction.
        """
        base_map = self._base_velocity_map  # (6, n)
        self._base_placement.inverse().action.dot(self._joint_jacobians, base_map)
        np.multiply(base_map, self._support_columns, out=base_map)  # -S_b^-1 S_j
        self._J_full.dot(self._velocity_map, self._J)

    def jacobian(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The joint-space stacked Jacobian J (m, n) at configuration q (a copy)."""
        q = as_vector(q, self.robot.nq, "q")
        data = self.kinematics(q)
        items: tuple[Task | Constraint, ...] = (*self.tasks, *self.constraints)
        for item, rows in zip(items, self._slices):
            self._J_full[rows] = item.jacobian(data)
        if self.robot.floating_base:
            self._eliminate_base()
        return self._J.copy()
