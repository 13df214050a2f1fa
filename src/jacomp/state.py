"""The measured robot state and the kinematics at it: what tasks, limits and the step read.

The role of Pink's and mink's ``Configuration``: one object holds q_a (nq,) and q̇_a (nv,) in
Pinocchio's layout and the Pinocchio data on which the kinematics the tasks declared
(`Kinematics`) have run. Tasks bind their writers to it once; each sample updates it in place.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .models.robot import Robot

__all__ = ["Kinematics", "RobotState"]


class Kinematics(NamedTuple):
    """What a task reads from the state's Pinocchio data, so that only that is computed.

    The joint Jacobians (``data.J``, WORLD) are always computed: every task Jacobian is made from
    them, and the floating-base elimination reads them (see `jacomp.stack`).
    """

    frames: tuple[int, ...] | None = ()
    """Frame ids whose placements (``data.oMf``) are read; None for all frames."""
    com: bool = False
    """The centre of mass and its Jacobian (``data.com[0]``, ``data.Jcom``)."""

    def union(self, other: Kinematics) -> Kinematics:
        """What both need."""
        if self.frames is None or other.frames is None:
            frames = None
        else:
            frames = tuple(sorted({*self.frames, *other.frames}))
        return Kinematics(frames, self.com or other.com)


class RobotState:
    """The measured state (q_a, q̇_a) of ``robot`` and the kinematics ``needs`` at it.

    ``q`` (nq,) and ``v`` (nv,) are updated in place by `update`, and so is ``data``: tasks
    may keep views into them (Pinocchio writes its results in place).
    """

    def __init__(self, robot: Robot, needs: Kinematics = Kinematics()) -> None:
        self.robot = robot
        self.needs = needs
        self.data = robot.model.createData()
        self.q = robot.q0.copy()
        """Measured configuration q_a (nq,), Pinocchio's layout (base pose first)."""
        self.v = np.zeros(robot.nv)
        """Measured velocity q̇_a (nv,), Pinocchio's layout (base twist first)."""

    def update(self, q: NDArray[np.float64], v: NDArray[np.float64] | None = None) -> pin.Data:
        """Take q (nq,) and v (nv,) as the measured state and run the kinematics the tasks need.

        The inputs are not checked (the compensator checks them once per sample).
        """
        np.copyto(self.q, q)
        if v is not None:
            np.copyto(self.v, v)
        model, data, needs = self.robot.model, self.data, self.needs
        if needs.com:  # also computes the joint Jacobians (Pinocchio's documentation)
            pin.jacobianCenterOfMass(model, data, self.q, False)
        else:
            pin.computeJointJacobians(model, data, self.q)
        if needs.frames is None:
            pin.updateFramePlacements(model, data)
        else:  # the few frames used: much cheaper than all of a humanoid's (121 for Talos)
            for frame_id in needs.frames:
                pin.updateFramePlacement(model, data, frame_id)
        return data

    @property
    def q_joints(self) -> NDArray[np.float64]:
        """Measured joint positions (n,), rad, in the order of ``robot.joint_names`` (a copy)."""
        return self.q[self.robot.idx_q]

    @property
    def v_joints(self) -> NDArray[np.float64]:
        """Measured joint velocities (n,), rad/s, in the order of ``robot.joint_names`` (a copy)."""
        return self.v[self.robot.idx_v]
