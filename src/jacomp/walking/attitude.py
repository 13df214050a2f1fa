"""Body attitude: the base's roll and pitch follow the plan's, measured by the IMU.

Joint encoder offsets, a sloped floor and the servos' compliance tilt the whole robot on its
stance foot: the kinematics of the commanded posture say the base is upright, the IMU says it
is not, and a CoM task that acts on the commanded posture cannot see it. A task on the base
frame's roll and pitch (world axes) closes that loop through the IMU, the body posture control
of position-controlled walkers (Kajita et al., IROS 2010, "Biped walking stabilization based on
linear inverted pendulum tracking", body inclination control):

    ω_c = K_A (θ_plan − θ_imu) + D_A (ω_plan − ω_gyro),

θ the base's tilt (the world x, y components of the rotation vector that takes the vertical to
the base's z axis), ω its angular velocity in world axes (the plan's is taken as zero: the
generated gaits keep the base upright), K_A = `FeedbackGains.attitude_gain` (1/s) and
D_A = `FeedbackGains.attitude_damping` (dimensionless): the task's Γ_P and Γ_D (Sec. II). With
the stance sole eliminated, the rows move the base relative to the stance sole (the stance leg),
the CoM task and the other sole's constraint hold the rest, and since the command q_d = q_t + Δq
integrates ω_c, the proportional term acts as an integral on the attitude error: a steady tilt
(an encoder offset along the stance leg, a slope) is removed entirely.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..models.robot import FLOATING_BASE_NQ, Robot, rotation_xyzw
from ..tasks import FrameTask
from .feedback import FeedbackGains
from .landing import tilt

__all__ = ["BodyAttitude", "planned_tilts"]


def planned_tilts(configurations: NDArray[np.float64]) -> NDArray[np.float64]:
    """θ_plan (N, 2), rad: the base's roll and pitch in each planned configuration (N, nq)."""
    return np.array([tilt(rotation_xyzw(q[3:FLOATING_BASE_NQ])) for q in configurations])


class BodyAttitude:
    """The base's tilt task of one stack and its target from the plan and the IMU."""

    def __init__(self, robot: Robot, plan: NDArray[np.float64], gains: FeedbackGains) -> None:
        """``plan`` (N, 2): θ_plan of each sample of the walk (`planned_tilts`), rad."""
        self.task = FrameTask(
            robot,
            robot.frame("base"),
            axes="",
            angular_axes="xy",
            gain_p=gains.attitude_gain,
            gain_d=gains.attitude_damping,
        )
        self._plan = plan
        self._zero = np.zeros(2)

    def set_target(self, k: int, q_a: NDArray[np.float64]) -> None:
        """Target at sample k for the estimated configuration q_a (nq,), whose base orientation is
        the IMU's: the measured rotation turned by θ_plan − θ_imu about world x and y, so that the
        task's error is that difference."""
        measured = rotation_xyzw(q_a[3:FLOATING_BASE_NQ])
        error = self._plan[k] - tilt(measured)
        turn = pin.exp3(np.array([error[0], error[1], 0.0]))
        self.task.set_target(pin.SE3(turn @ measured, np.zeros(3)), self._zero)
