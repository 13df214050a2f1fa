"""Landing attitude: the swing sole comes down parallel to the floor it last stood on.

A position-controlled biped whose torso sways, whose stance foot rolls onto an edge, or whose
joint encoders are offset carries its swing foot tilted: the precalculated swing is flat only
relative to the commanded posture, and the foot lands on an edge and stays there (a line of
support). The swing sole's world attitude is measured (the IMU's attitude through the encoders'
kinematics) and, during each single support, a tilt offset δ (roll, pitch about world axes) of
the swing sole's target relative to the stance sole is integrated,

    δ̇ = −K_L (θ_swing − θ_floor),

where θ_swing is the measured tilt of the swing sole and θ_floor that sole's own measured tilt
while it last bore weight. Comparing a sole with its own memory cancels the encoders' offsets
along its leg (both readings pass through the same chain) and follows a sloped floor; comparing
it with the world's vertical would not. δ is held in double support (both soles are on the
ground) and handed over at a support switch, where the old stance sole seen from the new one
is tilted by −δ. This is the swing-foot attitude control of position-controlled walkers
(Kajita et al., "Introduction to Humanoid Robotics", Sec. 4.6, landing orientation), realised
through the compensator's other-sole constraint.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

__all__ = ["FLOOR_TIME", "LOADED_RATIO", "MAX_TILT", "LandingAttitude", "tilt"]

FLOOR_TIME = 0.2
"""Time constant, s, of the low-pass that remembers a loaded sole's tilt (the floor under it)."""

LOADED_RATIO = 0.3
"""A sole bearing more than this fraction of the robot's weight stands on the floor."""

MAX_TILT = math.radians(6.0)
"""Largest |δ| per axis, rad: a swing foot is not turned further than this to land flat."""


def tilt(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """Roll and pitch (2,), rad, of a sole frame's rotation: the world x, y components of the
    rotation vector that takes the world's vertical to the sole's normal."""
    n_x, n_y, n_z = float(rotation[0, 2]), float(rotation[1, 2]), float(rotation[2, 2])
    s = math.hypot(n_x, n_y)  # sin of the angle; the axis is z × n / s = (-n_y, n_x) / s
    if s == 0.0:
        return np.zeros(2)
    scale = math.atan2(s, n_z) / s
    return np.array([-n_y * scale, n_x * scale])


class LandingAttitude:
    """The swing sole's tilt offset δ (2,), rad about world x and y (see the module)."""

    def __init__(self, *, gain: float, T: float) -> None:
        self.gain = gain
        self.T = T
        self.value = np.zeros(2)
        self._floor: NDArray[np.float64] | None = None
        self._blend = T / (FLOOR_TIME + T)

    def reset(self) -> None:
        """Start a walk: no offset; the floor is where the first sample's soles are."""
        self.value = np.zeros(2)
        self._floor = None

    def switch(self) -> None:
        """The support switched: the old stance sole, seen from the new one, is tilted by −δ."""
        self.value = -self.value

    def update(
        self,
        soles: tuple[pin.SE3, pin.SE3],
        *,
        swing: int | None,
        loaded: NDArray[np.bool_],
    ) -> NDArray[np.float64]:
        """δ̇ (2,), rad/s, after one sample: the soles' estimated placements, the swinging sole
        (None in double support) and which soles bear weight."""
        if self.gain == 0.0:
            return np.zeros(2)
        if self._floor is None:  # a walk starts standing on both soles
            self._floor = np.array([tilt(sole.rotation) for sole in soles])
        for i in (0, 1):
            if loaded[i] and i != swing:
                self._floor[i] += self._blend * (tilt(soles[i].rotation) - self._floor[i])
        if swing is None:
            return np.zeros(2)
        error = tilt(soles[swing].rotation) - self._floor[swing]
        previous = self.value.copy()
        self.value = np.minimum(np.maximum(self.value - self.gain * self.T * error, -MAX_TILT), MAX_TILT)
        return (self.value - previous) / self.T
