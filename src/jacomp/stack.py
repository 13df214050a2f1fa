"""The stack: concatenated Jacobian [J_t; J_c] and right-hand side [ẋ_c; c] (Sec. II).

For a floating-base robot the base is not commanded: a *support* frame (the stance sole) is
held by the ground, and its 6-D constraint S_b v_b + S_j q̇ = 0 is eliminated,
v_b = -S_b^-1 S_j q̇. The stacked Jacobian then acts through the joints only,
J = J_j - J_b S_b^-1 S_j (m, n): the paper's J in R^{m x n} with n actuated joints.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ._validation import as_vector
from .errors import InvalidTaskSet, RobotModelError
from .models.robot import FLOATING_BASE_NV, Robot
from .tasks import Constraint, Task
from .tasks.task import Writer

__all__ = ["TaskStack"]


class TaskStack:
    """Assembles tasks and constraints of one robot into J (m, n) and rhs (m,), m = m_t + m_c.

    `update` runs the kinematics at the measured state (q_a, v_a) and fills, in place:
    ``J`` (m, n) joint-space Jacobian, ``rhs`` [ẋ_c; c], ``x_err`` Δx_c (m_t,) and
    ``J_full`` (m, nv) in Pinocchio's velocity space.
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
        self.data = robot.model.createData()
        self.m_t = sum(t.dim for t in tasks)
        self.m_c = sum(c.dim for c in constraints)
        self.m = self.m_t + self.m_c
        if self.m > robot.n_joints:
            raise InvalidTaskSet(
                f"{self.m} task and constraint rows exceed the {robot.n_joints} joints of "
                f"{robot.name}; the method needs m <= n (Sec. II)"
            )
        self.labels = tuple(label for t in tasks for label in t.labels)
        self.constraint_labels = tuple(label for c in constraints for label in c.labels)
        bounds = np.cumsum([0, *(t.dim for t in tasks), *(c.dim for c in constraints)])
        self._slices = [slice(a, b) for a, b in itertools.pairwise(bounds)]
        self.gain_p = np.concatenate([t.gain_p for t in tasks])
        self.gain_d = np.concatenate([t.gain_d for t in tasks])
        self._damped = bool(self.gain_d.any())
        items = (*tasks, *(c.task for c in constraints))
        self._needs_com = any(t.needs_com for t in items)
        frame_ids = [t.frame_ids for t in items]
        self._all_frames = None in frame_ids
        self._frame_ids = tuple(sorted({i for ids in frame_ids if ids is not None for i in ids}))
        self.J_full = np.zeros((self.m, robot.nv))
        self.J = np.zeros((self.m, robot.n_joints)) if robot.floating_base else self.J_full
        self.rhs = np.zeros(self.m)
        # [Δx_c; ẋ_d; ẋ_a] in one buffer, so that rhs_t = [Γ_P Γ_D -Γ_D] [Δx_c; ẋ_d; ẋ_a] is one product
        self._task_state = np.zeros(3 * self.m_t)
        self.x_err, self.xdot_d, self._xdot_a = self._task_state.reshape(3, self.m_t)
        self._gains = np.hstack([np.diag(self.gain_p), np.diag(self.gain_d), -np.diag(self.gain_d)])
        self._J_t = self.J_full[: self.m_t]  # views, cheaper than slicing at each update
        self._rhs_t = self.rhs[: self.m_t]
        self._writers = self._bind_writers()
        if robot.floating_base:  # v = P q̇ (nv, n), P = [-S_b^-1 S_j; I]; its top rows vary
            n, nb = robot.n_joints, FLOATING_BASE_NV
            self._velocity_map = np.vstack([np.zeros((nb, n)), np.eye(n)])
            self._base_velocity_map = self._velocity_map[:nb]
            # views into data, updated in place by the kinematics
            self._base_placement = self.data.oMi[1]
            self._joint_jacobians = self.data.J[:, nb:]  # (6, n) WORLD
        self.targets_ready = False
        self.support: str | None = None
        self.set_support(support)

    def _bind_writers(self) -> list[Writer]:
        """The per-update copies into J_full, x_err, ẋ_d and c, bound once to data and row views."""
        data, slices, writers = self.data, self._slices, []
        for task, rows in zip(self.tasks, slices):
            writers.append(task.jacobian_writer(data, self.J_full[rows]))
            writers.append(task.error_writer(data, self.x_err[rows]))
            if self._damped:
                writers.append(_copier(task, "xdot_d", self.xdot_d[rows]))
        for constraint, rows in zip(self.constraints, slices[len(self.tasks) :]):
            writers.append(constraint.task.jacobian_writer(data, self.J_full[rows]))
            writers.append(_copier(constraint, "c", self.rhs[rows]))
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
        self._support_columns, self.support = columns, frame

    def kinematics(self, q: NDArray[np.float64]) -> pin.Data:
        """Run what the tasks need at configuration q (nq,): joint Jacobians, frames, CoM."""
        model, data = self.robot.model, self.data
        if self._needs_com:  # also computes the joint Jacobians (Pinocchio's documentation)
            pin.jacobianCenterOfMass(model, data, q, False)
        else:
            pin.computeJointJacobians(model, data, q)
        if self._all_frames:
            pin.updateFramePlacements(model, data)
        else:  # the few frames used: much cheaper than all of a humanoid's (121 for Talos)
            for frame_id in self._frame_ids:
                pin.updateFramePlacement(model, data, frame_id)
        return data

    def capture_targets(self) -> None:
        """Tasks without a user target hold their current value (call after `kinematics`)."""
        for task in self.tasks:
            if not task.has_target:
                task.capture_target(self.data)
        self.targets_ready = True

    def release_targets(self) -> None:
        """Tasks holding a captured value capture it again at the next `update`."""
        for task in self.tasks:
            task.release_target()
        self.targets_ready = False

    def update(self, q_a: NDArray[np.float64], v_a: NDArray[np.float64]) -> None:
        """Fill J, rhs = [Γ_P Δx_c + Γ_D (ẋ_d - ẋ_a); c] and x_err at the measured state."""
        self.kinematics(q_a)
        if not self.targets_ready:
            self.capture_targets()
        for write in self._writers:
            write()
        if self._damped:  # Γ_P Δx_c + Γ_D (ẋ_d - ẋ_a), with ẋ_a = J(q_a) q̇_a
            self._J_t.dot(v_a, self._xdot_a)  # ndarray.dot: cheaper than np.dot
            self._gains.dot(self._task_state, self._rhs_t)
        else:
            np.multiply(self.gain_p, self.x_err, out=self._rhs_t)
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
        self.J_full.dot(self._velocity_map, self.J)

    def jacobian(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The joint-space stacked Jacobian J (m, n) at configuration q (a copy)."""
        q = as_vector(q, self.robot.nq, "q")
        data = self.kinematics(q)
        items: tuple[Task | Constraint, ...] = (*self.tasks, *self.constraints)
        for item, rows in zip(items, self._slices):
            self.J_full[rows] = item.jacobian(data)
        if self.robot.floating_base:
            self._eliminate_base()
        return self.J.copy()


def _copier(owner: object, name: str, out: NDArray[np.float64]) -> Writer:
    """A writer of ``owner.name`` into ``out``, read at each call (set_target replaces it)."""

    def write() -> None:
        out[...] = getattr(owner, name)

    return write
