"""Feedback laws for the CoM correction ẋ_c of a walking robot, chosen by name.

Each law turns the plan and the estimated state into the CoM reference that the compensator's
CoM task realises with ẋ_c = Γ_P Δx + Γ_D Δẋ (Sec. II). All references are relative to the
*measured* stance sole, gravity-aligned by the IMU: the plan's CoM, ZMP and DCM are carried from
the planned stance sole onto the estimated one (position and heading), so that a drift of the
whole robot is not corrected by leaning.

Why the laws learn from step to step (measured, see docs/walking.md): within a step the measured
signals swing far more than the plan (the servos' compliance: on biped17 the ZMP of the F/T
sensors leaves the multibody ZMP of the plan by ±4 cm in every nominal single support), a CoM
shift first moves the ZMP the wrong way (p = c - c̈/ω² of the linear inverted pendulum), and
the sideways sway of a position-controlled biped is lightly damped. A loop on the measured CoM
or ZMP within the step (Γ_P = 1 s⁻¹ on the measured CoM; an integral of the ZMP error at
0.5 s⁻¹), sideways offsets learnt per stance foot, and a learnt gain on the sideways sway all
made walks fall that open loop survives. So, as iterative learning control does:

- the residual r = measured - predicted is averaged over each single support, and over the
  standing phase before the first step; the prediction is the plan shifted by the law's own
  offset o (a steady shift of the CoM shifts the ZMP by as much), so r estimates the
  disturbance itself and the law never chases its own correction;
- after each single support the disturbance estimate d moves toward the mean of the last left
  and the last right single support (a stride, so that an error that flips with the stance foot
  does not move it) by the fractions ``learning_rate`` forward and ``lateral_learning_rate``
  sideways; while the robot stands before the first step (quasi-static, safe) d follows r
  through a first-order filter of time constant `STANDING_TIME_CONSTANT`, so that a slope is
  compensated before the walk starts (for ``com``, only until the plan's CoM starts the weight
  shift: `LEARNS_WHILE_MOVING`);
- the CoM reference is the plan shifted by o = -d, |o| ≤ ``offset_limit``; o changes by steps
  that the CoM task spreads over 1/Γ_P.

The CoM task realises the reference on the commanded posture (q_t + Δq in the stance sole's
frame: kinematics, not a loop through the servos and the ground), so the only loop through the
robot is the slow learning one.

- ``com``: the paper's CoM law (Sec. II) on the CoM estimated from the encoders and the IMU,
  r = c_meas - (c_ref + o). It shifts the CoM forward uphill on a slope (Sec. II's example) and
  removes the servos' sag and the encoders' offsets as far as the kinematics see them.
- ``zmp``: ZMP feedback through the CoG (Sec. II, after Sugihara, Nakamura and Inoue, ICRA
  2002), r = p_meas - (p_ref + o) with the ZMP of the sole F/T sensors: the reference CoG moves
  by the learnt shift (its velocity stays the plan's; the shift changes by steps that the CoM
  task spreads over 1/Γ_P). It also sees what the kinematics cannot
  (mass errors, payloads): the CoM moves until the measured ZMP follows the plan on average.
- ``dcm``: ``zmp`` plus divergent-component-of-motion feedback within the step (Englsberger,
  Ott and Albu-Schäffer, IEEE T-RO 2015; Kajita et al., IROS 2010): ξ = c + ċ/ω, the commanded
  ZMP p_c = p_ref + (1 + k_ξ/ω)(ξ - ξ_ref) clipped to the support polygon, and the CoM reference
  shifted by δ, which follows the linear inverted pendulum with that ZMP relative to the plan,
  δ̈ = ω² (δ - (p_c - p_ref)), with a leak at the rate Γ_P that brings δ back to zero; |δ| is
  bounded by ``offset_limit`` too. For disturbances within a step (pushes); moving the swing foot
  is `jacomp.walking.stepping`.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal, NamedTuple, cast, get_args

import numpy as np
from numpy.typing import NDArray

from .._validation import non_negative, positive
from ..errors import InvalidParameter, RobotModelError
from ..models.robot import Robot
from ..support import convex_hull, polygon_margin

__all__ = [
    "DEFAULT_FEEDBACK",
    "FEEDBACKS",
    "Feedback",
    "FeedbackGains",
    "FeedbackLaw",
    "GainWarning",
    "Phase",
    "Reference",
    "default_feedback",
]

DEFAULT_FEEDBACK = "com"
"""The law used when neither the caller nor the robot description names one: the paper's. The
descriptions choose per robot (Talos: ``zmp``, whose F/T ZMP sees through encoder offsets that
mislead the ``com`` law's kinematic CoM; docs/walking.md)."""

SAFE_PREFIX = "safe_"
"""``[walking] safe_<gain>`` in a description: the measured safe limit of that gain."""


class GainWarning(UserWarning):
    """A requested gain above the robot's measured safe limit (``[walking] safe_<gain>``)."""


Feedback = Literal["com", "zmp", "dcm"]
"""The walking feedback laws: CoM, ZMP or DCM (docs/walking.md)."""
FEEDBACKS: tuple[Feedback, ...] = get_args(Feedback)
"""Every `Feedback`."""


@dataclass(frozen=True)
class FeedbackGains:
    """Gains of the walking feedback (units in each field); defaults from the robot description."""

    gain_p: float = 10.0
    """Γ_P of the CoM task on the commanded posture, 1/s (kinematics: fast)."""
    gain_d: float = 0.0
    """Γ_D of the CoM task, dimensionless."""
    learning_rate: float = 0.3
    """Fraction by which the forward disturbance estimate moves toward a stride's mean residual."""
    lateral_learning_rate: float = 0.1
    """The same sideways, where the sway of a position-controlled biped is lightly damped."""
    gain_dcm: float = 2.0
    """k_ξ of the ``dcm`` law, 1/s."""
    offset_limit: float = 0.03
    """Largest |o| and |δ|, m."""
    posture_gain: float = 0.5
    """Rate at which Δq returns to zero in the null space of the stack, 1/s."""
    landing_gain: float = 0.0
    """K_L of the swing sole's landing attitude (`jacomp.walking.landing`), 1/s; 0: off."""
    attitude_gain: float = 0.0
    """K_A of the body attitude task (`jacomp.walking.attitude`), 1/s; 0: off."""
    attitude_damping: float = 0.0
    """D_A of the body attitude task on the gyroscope's rate (dimensionless); needs K_A > 0."""
    foot_damping: float = 0.0
    """D of the foot damping control of the loaded ankles (`jacomp.walking.foot_damping`),
    N·m·s/rad; 0: off."""

    @classmethod
    def for_robot(cls, robot: Robot, **overrides: float) -> FeedbackGains:
        """The description's ``[walking]`` gains, then ``overrides``; warns (`GainWarning`)
        for any gain above the description's measured ``safe_<gain>``."""
        names = [f.name for f in dataclasses.fields(cls)]
        values: dict[str, float] = {}
        limits: dict[str, float] = {}
        for key, value in robot.walking.items():
            if key in ("feedback", "stepping"):
                continue
            number = float(cast(float, value))  # the other [walking] values are numbers
            if key.startswith(SAFE_PREFIX) and key[len(SAFE_PREFIX) :] in names:
                limits[key[len(SAFE_PREFIX) :]] = number
            elif key in names:
                values[key] = number
            else:
                raise RobotModelError(
                    f"{robot.name}: unknown [walking] key {key!r}; valid: feedback, stepping, "
                    f"{', '.join(names)}, and {SAFE_PREFIX}<gain> for a measured limit"
                )
        unknown = sorted(set(overrides) - set(names))
        if unknown:
            raise InvalidParameter(f"unknown gains {', '.join(unknown)}; valid: {', '.join(names)}")
        gains = cls(**{**values, **overrides})
        warn_above_limits(robot, gains, limits)
        return gains

    def __post_init__(self) -> None:
        positive(self.gain_p, "gain_p (Gamma_P, 1/s)")
        for name in (
            "gain_d",
            "gain_dcm",
            "offset_limit",
            "posture_gain",
            "landing_gain",
            "attitude_gain",
            "attitude_damping",
            "foot_damping",
        ):
            non_negative(getattr(self, name), name)
        if self.attitude_damping > 0.0 and self.attitude_gain == 0.0:
            raise InvalidParameter(
                f"attitude_damping = {self.attitude_damping:g} needs the attitude task on: "
                "set attitude_gain > 0"
            )
        for name in ("learning_rate", "lateral_learning_rate"):
            rate = non_negative(getattr(self, name), name)
            if rate > 1.0:
                raise InvalidParameter(f"{name} must be in [0, 1], got {rate}")


def warn_above_limits(robot: Robot, gains: FeedbackGains, limits: Mapping[str, float] | None = None) -> None:
    """`GainWarning` for each gain above the robot's measured safe limit."""
    if limits is None:
        limits = {
            key[len(SAFE_PREFIX) :]: float(cast(float, value))
            for key, value in robot.walking.items()
            if key.startswith(SAFE_PREFIX)
        }
    for name, limit in limits.items():
        value = getattr(gains, name, None)
        if value is not None and value > limit:
            warnings.warn(
                f"{robot.name}: {name} = {value:g} is above its measured safe limit {limit:g} "
                "(nominal walks fell beyond it; see jacomp.walking.safety)",
                GainWarning,
                stacklevel=3,
            )


def default_feedback(robot: Robot) -> Feedback:
    """The robot description's ``[walking] feedback``, else `DEFAULT_FEEDBACK`."""
    feedback = robot.walking.get("feedback", DEFAULT_FEEDBACK)
    if feedback not in FEEDBACKS:
        raise RobotModelError(
            f"{robot.name}: [walking] feedback must be one of {', '.join(FEEDBACKS)}, got {feedback!r}"
        )
    return feedback


STANDING_TIME_CONSTANT = {"com": 0.5, "zmp": 4.0, "dcm": 4.0}
"""Time constant of the disturbance estimate while standing before the first step, s. The ZMP
laws' is slower: a CoM shift moves the ZMP the wrong way first (a zero at s = ω), and the whole
robot rocking on its ankles is lightly damped; a ZMP loop at 1/0.5 s⁻¹ made every nominal G1
walk fall and one at 1/1.5 s⁻¹ half of the nominal Talos walks (a growing 1.2 Hz pitch
oscillation before the first step)."""


STILL_DISTANCE = 0.001
"""How far the plan's CoM moves from its start, m, before the plan no longer counts as still."""

LEARNS_WHILE_MOVING = {"com": False, "zmp": True, "dcm": True}
"""Whether the standing filter runs on through the weight shift that precedes the first lift-off.
The preview controller starts that shift up to 1.7 s before the lift-off (the CoM 1 mm off its
start 0.8 s in on the G1, 1.1 s on biped17, 0.7 s on Talos, all lifting off at 2.1-2.4 s), and
the servos' lag behind it is a residual that is no disturbance: on the G1 with ±1° encoder
offsets the `com` law learnt from it a lateral offset of 15 mm away from the first stance foot
(fed the simulator's true state), and the robot fell sideways after the first landing; the
offset of its 0.5 s filter then stops where the plan starts moving. The ZMP laws' 4 s filter
moves little in the shift, and their campaigns were measured with it running on
(docs/walking.md, "The feedback laws")."""


class Reference(NamedTuple):
    """The CoM reference for one sample and what the law computed on the way (world frame)."""

    com: NDArray[np.float64]
    """CoM position reference (2,), m."""
    com_velocity: NDArray[np.float64]
    """CoM velocity reference (2,), m/s."""
    zmp_command: NDArray[np.float64]
    """The ZMP the law asks for (2,), m (the plan's for ``com`` and ``zmp``)."""
    offset: NDArray[np.float64]
    """The law's shift of the CoM reference from the plan (2,), m."""


class Phase(NamedTuple):
    """Where the walk is."""

    stance: int
    """Stance foot, 0 left, 1 right."""
    single_support: bool
    walking: bool
    """False while standing before the first step."""
    moving: bool = False
    """True once the plan's CoM has left its start (`STILL_DISTANCE`)."""


class FeedbackLaw:
    """One of `FEEDBACKS`, with its state: the learnt disturbance and the DCM law's shift."""

    def __init__(self, feedback: Feedback, gains: FeedbackGains, *, omega: float, T: float) -> None:
        if feedback not in FEEDBACKS:
            raise InvalidParameter(f"feedback must be one of {', '.join(FEEDBACKS)}, got {feedback!r}")
        self.feedback, self.gains = feedback, gains
        self.omega, self.T = positive(omega, "omega"), positive(T, "T")
        self._rates = np.array([gains.learning_rate, gains.lateral_learning_rate])
        self._standing_gain = T / STANDING_TIME_CONSTANT[feedback]
        self._disturbance = np.zeros(2)  # d, m
        self._sum = np.zeros(2)  # residuals of the current window
        self._count = 0
        self._window = -1  # -1 none, 0/1 a single support on that foot, 2 the standing phase
        self._strides = np.full((2, 2), np.nan)  # the last single support's mean on each foot
        self._shift = np.zeros(2)  # δ of the DCM law
        self._shift_velocity = np.zeros(2)

    def reset(self) -> None:
        """Forget what was learnt: back to the state at the start of a walk."""
        for state in (self._disturbance, self._sum, self._shift, self._shift_velocity):
            state[...] = 0.0
        self._strides[...] = np.nan
        self._count, self._window = 0, -1

    @property
    def offset(self) -> NDArray[np.float64]:
        """The learnt offset o = -d of the CoM reference (2,), m."""
        limit = self.gains.offset_limit
        return np.minimum(np.maximum(-self._disturbance, -limit), limit)

    def reference(
        self,
        phase: Phase,
        *,
        com_plan: NDArray[np.float64],
        com_velocity_plan: NDArray[np.float64],
        zmp_plan: NDArray[np.float64],
        com: NDArray[np.float64],
        com_velocity: NDArray[np.float64],
        zmp: NDArray[np.float64],
        support: NDArray[np.float64],
    ) -> Reference:
        """The reference from the plan (already on the measured stance sole) and the estimate.

        Arguments are (2,) world-frame vectors: the plan's CoM, CoM velocity and ZMP, the
        estimated CoM and CoM velocity, the measured ZMP (NaN without contact), and
        ``support`` the corners (k, 2) of the support polygon of the soles on the ground (read
        by ``dcm`` only).
        """
        standing = not phase.walking and (LEARNS_WHILE_MOVING[self.feedback] or not phase.moving)
        window = 2 if standing else (phase.stance if phase.single_support else -1)
        if window != self._window:
            self._learn()
            self._window = window
        offset = self.offset
        if window >= 0:
            measured, planned = (com, com_plan) if self.feedback == "com" else (zmp, zmp_plan)
            residual = measured - (planned + offset)
            finite = np.isfinite(residual).all()  # else no contact force to measure a ZMP from
            if finite and window == 2:
                self._disturbance += self._standing_gain * (residual - self._disturbance)
            elif finite:
                self._sum += residual
                self._count += 1
        if self.feedback != "dcm":
            return Reference(com_plan + offset, com_velocity_plan, zmp_plan, offset)
        omega, gains, T, limit = self.omega, self.gains, self.T, self.gains.offset_limit
        dcm_error = (com + com_velocity / omega) - (com_plan + offset + com_velocity_plan / omega)
        command = _clip_to_polygon(zmp_plan + (1.0 + gains.gain_dcm / omega) * dcm_error, support)
        leak = gains.gain_p
        acceleration = omega**2 * (self._shift - (command - zmp_plan))
        acceleration -= 2.0 * leak * self._shift_velocity + leak**2 * self._shift
        self._shift_velocity = self._shift_velocity + T * acceleration
        self._shift = np.clip(self._shift + T * self._shift_velocity, -limit, limit)
        return Reference(
            com_plan + offset + self._shift,
            com_velocity_plan + self._shift_velocity,
            command,
            offset + self._shift,
        )

    def _learn(self) -> None:
        """At the end of a window: move d toward what it says (see the module's docstring)."""
        window, count = self._window, self._count
        mean = self._sum / count if count else None
        self._sum[:] = 0.0
        self._count = 0
        if mean is None:
            return
        self._strides[window] = mean
        if not np.isnan(self._strides).any():
            self._disturbance += self._rates * (self._strides.mean(axis=0) - self._disturbance)


def _clip_to_polygon(point: NDArray[np.float64], corners: NDArray[np.float64]) -> NDArray[np.float64]:
    """The nearest point of the convex hull of ``corners`` (k, 2) to ``point`` (2,)."""
    if polygon_margin(corners, point) >= 0.0:
        return point
    vertices = convex_hull(corners)
    best, best_distance = point, math.inf
    for a, b in zip(vertices, np.roll(vertices, -1, axis=0)):
        edge = b - a
        u = float(np.clip((point - a) @ edge / (edge @ edge), 0.0, 1.0))
        candidate = a + u * edge
        distance = float(np.sum((candidate - point) ** 2))
        if distance < best_distance:
            best, best_distance = candidate, distance
    return best
