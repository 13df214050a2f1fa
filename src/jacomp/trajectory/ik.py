"""Whole-body inverse kinematics on jacomp's own stack: CoM, both soles and trunk orientation.

Used offline to turn a walking plan into joint angles. The stance sole is the stack's support
(its pose fixes the base), and Newton iterations q_j += J^* e on the joint-space stacked
Jacobian J (m = 3 CoM + 6 swing sole + 3 trunk rows) drive the other targets; each iterate is
clipped to the joint limits.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector, positive
from ..errors import InvalidParameter, RobotModelError
from ..inverses import SRInverse
from ..models.robot import FLOATING_BASE_NQ, Robot
from ..stack import TaskStack
from ..tasks import ComTask, FrameTask
from .footsteps import Side

__all__ = ["IKResult", "WholeBodyIK"]


class IKResult(NamedTuple):
    """The whole-body IK's configuration and how far it is from its targets."""

    q: NDArray[np.float64]
    """Full configuration (nq,) with the base that puts the support sole on its target."""
    residual: float
    """Largest remaining task error, m or rad."""
    iterations: int


class WholeBodyIK:
    """CoM (x, y, z), swing sole (6-D) and trunk orientation (3) with the stance sole as support.

    ``trunk`` is a frame role or name (default: the description's ``trunk`` role, else
    ``torso``, else ``base``).
    ``k`` is a small SR weighting that keeps the Newton steps bounded near stretched knees.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        trunk: str | None = None,
        tolerance: float = 1e-7,
        max_iterations: int = 50,
        k: float = 1e-8,
    ) -> None:
        if not robot.floating_base:
            raise RobotModelError(f"{robot.name} has a fixed base; whole-body IK is for floating-base robots")
        self.robot = robot
        self.soles = {side: robot.frame(f"{side}_sole") for side in ("left", "right")}
        if trunk is None:
            trunk = robot.frames.get("trunk", robot.frames.get("torso", robot.frames.get("base")))
        elif trunk in robot.frames:
            trunk = robot.frames[trunk]
        if trunk is None:
            raise RobotModelError(f"{robot.name}'s description names no torso or base frame; pass trunk=")
        self.tolerance = positive(tolerance, "tolerance")
        self.max_iterations = int(max_iterations)
        self.com = ComTask(robot, axes="xyz", gain_p=1.0, gain_d=0.0)
        self.trunk = FrameTask(robot, trunk, axes="", angular_axes="xyz", gain_p=1.0, gain_d=0.0)
        self.feet = {
            side: FrameTask(robot, frame, axes="xyz", angular_axes="xyz", gain_p=1.0, gain_d=0.0)
            for side, frame in self.soles.items()
        }
        swing = {"left": "right", "right": "left"}
        self._stacks = {
            side: TaskStack(robot, [self.com, self.feet[swing[side]], self.trunk], support=self.soles[side])
            for side in ("left", "right")
        }
        self._inverse = SRInverse(k)
        self._data = robot.model.createData()
        self._support_ids = {side: robot.frame_id(frame) for side, frame in self.soles.items()}
        self._lower = robot.model.lowerPositionLimit[robot.idx_q]
        self._upper = robot.model.upperPositionLimit[robot.idx_q]

    def _place_base(self, q: NDArray[np.float64], support: Side, target: pin.SE3) -> None:
        """Move the base so that the support sole is exactly at ``target`` (in place)."""
        model, data = self.robot.model, self._data
        pin.framesForwardKinematics(model, data, q)
        base = pin.XYZQUATToSE3(q[:FLOATING_BASE_NQ])
        corrected = target * data.oMf[self._support_ids[support]].actInv(base)
        q[:FLOATING_BASE_NQ] = pin.SE3ToXYZQUAT(corrected)

    def solve(
        self,
        q_init: ArrayLike,
        *,
        com: ArrayLike,
        left: pin.SE3,
        right: pin.SE3,
        trunk: ArrayLike,
        support: Side,
    ) -> IKResult:
        """Joint angles for the targets: CoM (3,) m, sole poses, trunk rotation (3, 3), world frame."""
        if support not in self._stacks:
            raise InvalidParameter(f"support must be 'left' or 'right', got {support!r}")
        robot = self.robot
        q = as_vector(q_init, robot.nq, "q_init").copy()
        targets = {"left": left, "right": right}
        self.com.set_target(as_vector(com, 3, "com target"))
        for side, task in self.feet.items():
            task.set_target(targets[side])
        self.trunk.set_target(pin.SE3(np.asarray(trunk, dtype=float), np.zeros(3)))
        stack = self._stacks[support]
        zeros = np.zeros(robot.nv)
        residual = np.inf
        for iteration in range(1, self.max_iterations + 1):
            self._place_base(q, support, targets[support])
            stack.update(q, zeros)
            residual = float(np.abs(stack.rhs).max())
            if residual < self.tolerance:
                return IKResult(q, residual, iteration)
            step = self._inverse.solve(stack.J, stack.rhs).v
            q[robot.idx_q] = np.clip(q[robot.idx_q] + step, self._lower, self._upper)  # stay in limits
        return IKResult(q, residual, self.max_iterations)
