"""Plant-only model errors and disturbances: what the real robot has and the controller's model lacks.

The controller (tasks, compensator, estimator) always uses the nominal Pinocchio model; these
change only the MuJoCo plant. Every field is validated on construction, so that a campaign
fails before its first trial, not in the middle of it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector, non_negative, positive
from ..errors import InvalidParameter

__all__ = ["ModelErrors", "Payload", "Push", "Slope", "SlopeDirection"]

SlopeDirection = Literal["up", "down", "left", "right"]
"""Which way the floor rises, seen from the robot's start heading (+x): ``up`` rises ahead
(the walk goes uphill), ``down`` falls ahead, ``left`` and ``right`` rise to that side."""


@dataclass(frozen=True)
class Slope:
    """A tilted floor: a plane through the world origin (between the start feet), ``angle`` rad."""

    angle: float
    direction: SlopeDirection = "up"

    def __post_init__(self) -> None:
        angle = float(self.angle)
        if not math.isfinite(angle) or not 0.0 <= angle < math.radians(30):
            raise InvalidParameter(f"slope angle must be in [0, 30°) (radians), got {self.angle}")
        if self.direction not in get_args(SlopeDirection):
            raise InvalidParameter(
                f"slope direction must be one of {', '.join(get_args(SlopeDirection))}, "
                f"got {self.direction!r}"
            )
        object.__setattr__(self, "angle", angle)

    @property
    def rotation(self) -> NDArray[np.float64]:
        """Rotation (3, 3) from the flat floor to the sloped one (world frame)."""
        sign = {"up": -1.0, "down": 1.0, "left": 1.0, "right": -1.0}[self.direction]
        axis = np.array([0.0, 1.0, 0.0] if self.direction in ("up", "down") else [1.0, 0.0, 0.0])
        return pin.exp3(sign * self.angle * axis)


@dataclass(frozen=True)
class Payload:
    """A point mass ``mass`` kg rigidly fixed to ``body`` at ``offset`` (3,) m in the body frame."""

    mass: float
    body: str
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        positive(self.mass, "payload mass (kg)")
        offset = as_vector(self.offset, 3, "payload offset (m)")
        object.__setattr__(self, "offset", tuple(float(v) for v in offset))


@dataclass(frozen=True)
class Push:
    """A force on ``body`` over ``duration`` s from ``time`` s: the impulse ``impulse`` (3,) N s.

    Use `Push.from_velocity` to give it as a change Δv of the whole robot's CoM velocity.
    """

    time: float
    impulse: tuple[float, float, float]
    body: str = "base"
    duration: float = 0.05

    def __post_init__(self) -> None:
        non_negative(self.time, "push time (s)")
        positive(self.duration, "push duration (s)")
        impulse = as_vector(self.impulse, 3, "push impulse (N s)")
        object.__setattr__(self, "impulse", tuple(float(v) for v in impulse))

    @classmethod
    def from_velocity(
        cls, *, time: float, delta_v: ArrayLike, mass: float, body: str = "base", duration: float = 0.05
    ) -> Push:
        """The push that changes the CoM velocity of a robot of ``mass`` kg by ``delta_v`` (3,) m/s."""
        dv = as_vector(delta_v, 3, "push delta_v (m/s)")
        return cls(time=time, impulse=tuple(positive(mass, "mass") * dv), body=body, duration=duration)

    @property
    def force(self) -> NDArray[np.float64]:
        """The constant force (3,) N applied during the push, world frame."""
        return np.asarray(self.impulse) / self.duration


@dataclass(frozen=True)
class ModelErrors:
    """What differs between the plant and the controller's model (all default to none).

    Masses: ``mass_scale`` multiplies the mass and inertia of every body (a float) or of named
    MuJoCo bodies (a mapping); ``com_offset`` moves named bodies' centres of mass (3,) m in the
    body frame; ``payload`` adds a point mass. Ground: ``slope`` tilts the floor (the robot starts
    on it), ``friction`` is the floor's sliding friction coefficient. Joints (n,) in
    ``robot.joint_names`` order, or a scalar for all: ``encoder_offset`` rad is added to what
    the encoders read (the servo then holds the joint that far off), ``servo_gain_scale``
    multiplies the servo's K_P and K_D, ``effort_scale`` the URDF effort limits (None: no
    torque limit). ``pushes`` are external impulses; ``sole_scale`` resizes the plant's soles.
    """

    mass_scale: float | Mapping[str, float] = 1.0
    com_offset: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    payload: Payload | None = None
    slope: Slope | None = None
    friction: float = 1.0
    encoder_offset: float | tuple[float, ...] = 0.0
    servo_gain_scale: float | tuple[float, ...] = 1.0
    effort_scale: float | None = 1.0
    pushes: tuple[Push, ...] = ()
    sole_scale: float = 1.0
    """Size factor of the plant's sole rectangles (feet wider or longer than the model's, e.g.
    with pads)."""

    def __post_init__(self) -> None:
        positive(self.sole_scale, "sole_scale")
        if isinstance(self.mass_scale, Mapping):
            for name, scale in self.mass_scale.items():
                positive(scale, f"mass_scale[{name!r}]")
        else:
            positive(self.mass_scale, "mass_scale")
        for name, offset in self.com_offset.items():
            as_vector(offset, 3, f"com_offset[{name!r}] (m)")
        positive(self.friction, "friction")
        if self.effort_scale is not None:
            positive(self.effort_scale, "effort_scale")
        _joint_values(self.encoder_offset, None, "encoder_offset (rad)")
        gains = _joint_values(self.servo_gain_scale, None, "servo_gain_scale")
        if (gains <= 0).any():
            raise InvalidParameter(f"servo_gain_scale must be positive, got {gains.tolist()}")
        pushes = tuple(self.pushes)
        if not all(isinstance(p, Push) for p in pushes):
            raise InvalidParameter(f"pushes must be Push objects, got {pushes!r}")
        object.__setattr__(self, "pushes", pushes)

    def joint_values(
        self, name: Literal["encoder_offset", "servo_gain_scale"], n: int
    ) -> NDArray[np.float64]:
        """``encoder_offset`` or ``servo_gain_scale`` as a vector (n,)."""
        return _joint_values(getattr(self, name), n, name)


def _joint_values(value: float | tuple[float, ...], n: int | None, name: str) -> NDArray[np.float64]:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(1 if n is None else n, float(array))
    return as_vector(array, array.size if n is None else n, name)
