"""State estimation from the sensors a walking robot has (encoders, pelvis IMU, ankle F/T).

The base orientation is the IMU's attitude; the base position follows from leg odometry: the
stance sole is assumed to stay where it was when it became the stance sole, and the base is
placed so that the kinematics (encoders) put that sole there. The base velocity follows from
the same assumption (the stance sole does not move) with the gyroscope's angular velocity.
The ZMP is the centre of pressure of the soles' F/T wrenches (Kajita et al., "Introduction to
Humanoid Robotics", Sec. 3.3).

Which sole is the stance sole: the plan's (``stance="plan"``, the default), or the one the F/T
sensors say bears the robot (``stance="force"``): the other sole takes over when it carries more
than `LOADED_SHARE` of the measured normal force. The plan's is right while the robot walks as
planned; after a push or a step moved by the step adjustment a foot lands before or after its
plan, and odometry from a sole that is in the air runs away (measured on Talos pushed 0.4 m/s
toward its stance foot, wide steps allowed: the estimated base 13 cm from the true one with the
plan's stance sole, within 3 cm with the loaded sole's; docs/walking.md).
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple, get_args

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..errors import InvalidParameter
from ..models.robot import FLOATING_BASE_NQ, FLOATING_BASE_NV, Robot
from ..sim.plant import MujocoPlant
from ..sim.sensors import Measurement
from ..trajectory.footsteps import SIDES

__all__ = [
    "CONTACT_FORCE_RATIO",
    "LOADED_SHARE",
    "STANCES",
    "GroundTruth",
    "RobotState",
    "Stance",
    "StateEstimator",
]

CONTACT_FORCE_RATIO = 0.05
"""A sole whose normal force exceeds this fraction of the robot's weight counts in the ZMP."""

LOADED_SHARE = 0.7
"""With ``stance="force"``, the other sole becomes the stance sole when it bears more than this
share of the soles' measured normal force (hysteresis: in double support the stance sole stays
until the weight has moved)."""

Stance = Literal["plan", "force"]
"""Where `StateEstimator` takes its stance sole from: the plan's support, or the F/T sensors."""
STANCES: tuple[Stance, ...] = get_args(Stance)
"""Every `Stance`."""


class RobotState(NamedTuple):
    """The estimated state of a walking robot at one sample (world frame of the estimate)."""

    q: NDArray[np.float64]
    """Configuration (nq,) in Pinocchio's layout."""
    v: NDArray[np.float64]
    """Velocity (nv,)."""
    com: NDArray[np.float64]
    """CoM of the controller's model at q (3,), m."""
    com_velocity: NDArray[np.float64]
    """(3,), m/s."""
    soles: tuple[pin.SE3, pin.SE3]
    """World placements of the left and right sole frames."""
    zmp: NDArray[np.float64]
    """Measured ZMP (centre of pressure) on the ground (2,), m; NaN without contact."""
    normal_force: NDArray[np.float64]
    """Normal force under each sole (2,), N."""


class _Kinematics(NamedTuple):
    com: NDArray[np.float64]
    com_velocity: NDArray[np.float64]
    soles: tuple[pin.SE3, pin.SE3]


class StateEstimator:
    """Base pose and velocity from leg odometry and the IMU; ZMP from the ankle F/T sensors."""

    def __init__(self, robot: Robot, *, stance: Stance = "plan") -> None:
        if stance not in STANCES:
            raise InvalidParameter(f"stance must be one of {', '.join(STANCES)}, got {stance!r}")
        self.robot = robot
        self.stance = stance
        """Where the stance sole comes from: ``"plan"`` or ``"force"`` (see the module)."""
        self._data = robot.model.createData()
        self._sole_ids = tuple(robot.frame_id(robot.frame(f"{s}_sole")) for s in SIDES)
        self._weight = float(sum(i.mass for i in robot.model.inertias) * -robot.model.gravity.linear[2])
        self._anchor = np.zeros(3)
        self._stance = 0
        self._q = robot.q0.copy()
        self._v = np.zeros(robot.nv)

    def reset(self, q: NDArray[np.float64], stance: int) -> None:
        """Start from configuration q (nq,) with sole ``stance`` (0 left, 1 right) on the ground."""
        self._q = q.copy()
        self._stance = stance
        pin.framesForwardKinematics(self.robot.model, self._data, self._q)
        self._anchor = self._data.oMf[self._sole_ids[stance]].translation.copy()

    def update(self, m: Measurement, stance: int) -> RobotState:
        """The state for measurement ``m`` when the plan's stance sole is ``stance`` (0 left, 1
        right): the one held at rest, or with ``stance="force"`` the loaded one."""
        robot, model, data = self.robot, self.robot.model, self._data
        normal = np.maximum(m.wrenches[:, 2], 0.0)  # the soles' normal forces, N
        if self.stance == "force":
            stance = self._loaded(normal)
        if stance != self._stance:  # the new stance sole stays where the estimate has it now
            pin.framesForwardKinematics(model, data, self._q)
            self._anchor = data.oMf[self._sole_ids[stance]].translation.copy()
            self._stance = stance
        q, v = self._q, self._v
        q[robot.idx_q] = m.q_joints
        q[:3] = 0.0
        orientation = m.imu_orientation
        q[3:FLOATING_BASE_NQ] = orientation / math.sqrt(orientation.dot(orientation))
        sole = self._sole_ids[stance]
        # one kinematics pass with the base at the origin: the base's position shifts positions only
        pin.jacobianCenterOfMass(model, data, q, False)  # also the joint Jacobians
        placements = [pin.updateFramePlacement(model, data, i) for i in self._sole_ids]
        shift = self._anchor - placements[stance].translation
        q[:3] = shift
        # stance sole at rest: J_lin [v_b; w_b; q̇] = 0 gives the base's linear velocity (base frame)
        v[3:FLOATING_BASE_NV] = m.imu_angular_velocity
        v[robot.idx_v] = m.v_joints
        jacobian = pin.getFrameJacobian(model, data, sole, pin.LOCAL)[:3]
        # the base's block of J_lin is the rotation from the base to the sole frame: its inverse
        # is its transpose
        v[:3] = jacobian[:, :3].T @ (-jacobian[:, 3:] @ v[3:])
        soles = tuple(_shifted(p, shift) for p in placements)
        com = data.com[0] + shift
        zmp = self._zmp(m.wrenches, normal, soles)
        return RobotState(q.copy(), v.copy(), com, data.Jcom @ v, soles, zmp, normal)

    def _loaded(self, normal: NDArray[np.float64]) -> int:
        """The stance sole by the soles' normal forces (2,), N: the current one until the other
        bears more than `LOADED_SHARE` of them (and the robot stands on the ground at all)."""
        stance, total = self._stance, float(normal.sum())
        if total > CONTACT_FORCE_RATIO * self._weight and normal[1 - stance] > LOADED_SHARE * total:
            return 1 - stance
        return stance

    def _kinematics(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> _Kinematics:
        model, data = self.robot.model, self._data
        pin.centerOfMass(model, data, q, v)
        pin.updateFramePlacements(model, data)
        soles = (data.oMf[self._sole_ids[0]].copy(), data.oMf[self._sole_ids[1]].copy())
        return _Kinematics(data.com[0].copy(), data.vcom[0].copy(), soles)

    def _zmp(
        self, wrenches: NDArray[np.float64], normal: NDArray[np.float64], soles: tuple[pin.SE3, pin.SE3]
    ) -> NDArray[np.float64]:
        """Centre of pressure of the sole wrenches (2, 6) in their sole frames, with their normal
        forces (2,), world (2,)."""
        moment_x = moment_y = total = 0.0  # in plain floats on the two soles
        threshold = CONTACT_FORCE_RATIO * self._weight
        for wrench, placement, force in zip(wrenches.tolist(), soles, normal.tolist()):
            if force < threshold:
                continue
            x, y = -wrench[4] / force, wrench[3] / force  # CoP in the sole frame (z = 0)
            (r00, r01), (r10, r11) = placement.rotation[:2, :2].tolist()
            t_x, t_y = placement.translation[:2].tolist()
            moment_x += force * (r00 * x + r01 * y + t_x)
            moment_y += force * (r10 * x + r11 * y + t_y)
            total += force
        return np.array([moment_x / total, moment_y / total]) if total > 0 else np.full(2, np.nan)


def _shifted(placement: pin.SE3, shift: NDArray[np.float64]) -> pin.SE3:
    """A copy of ``placement`` translated by ``shift`` (3,), m."""
    shifted = placement.copy()
    shifted.translation += shift
    return shifted


class GroundTruth(StateEstimator):
    """The simulator's own state and contact centre of pressure, for diagnosis (not a sensor)."""

    def __init__(self, robot: Robot, plant: MujocoPlant) -> None:
        super().__init__(robot)
        self.plant = plant

    def update(self, m: Measurement, stance: int) -> RobotState:
        """The plant's true state and the floor's centre of pressure (m, world); ``m``, ``stance`` unused."""
        q, v = self.plant.state()
        kinematics = self._kinematics(q, v)
        contact = self.plant.ground_contact()
        normal = np.array([contact.force if f"{s}_sole" in contact.soles else 0.0 for s in SIDES])
        return RobotState(q, v, *kinematics, contact.cop.copy(), normal)
