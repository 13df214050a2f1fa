"""Moving the swing foot: where it lands relative to the stance foot, and the path to it.

Sec. III's "move swing leg outwards", generalised to "move it where the robot must land": the
other sole's target relative to the stance sole is the plan's plus an offset o (stance sole
frame, x forward, y left, m), and the compensator's 6-D constraint on that sole follows it.

Step adjustment from the divergent component of motion (Englsberger, Ott and Albu-Schäffer,
IEEE T-RO 2015; Khadiv, Herzog, Moosavian and Righetti, "Step timing adjustment: a step toward
generating robust gaits", Humanoids 2016, and their 2016 "stepping stabilization using DCM
tracking and step adjustment"): on the linear inverted pendulum with the ZMP held at the stance
foot, the DCM ξ = c + ċ/ω evolves as ξ(t) = p + (ξ(0) - p) e^{ω t}, so an error Δξ of the DCM
now is Δξ e^{ω τ} at the touchdown τ seconds later. Landing that much further keeps the DCM where
the plan has it relative to the new stance foot: Δ = Δξ e^{ω τ}, minus a dead band so that there
is no adjustment without a disturbance, frozen over the last part of the swing, and bounded by
the kinematic reach (forward and sideways) and by not crossing the stance foot.

After an adjusted landing the offset is carried over to the next stance: seen from the new stance
foot, the old one is at -o from its plan, and the next swing brings it back to 0, so the
following footsteps of the plan shift with the adjusted one (the compensator's targets, carried
onto the measured stance sole, shift with them).

A pushed swing foot also lands early, while the plan still has it in the air and the other foot
as the stance: with ``catch_up`` the plan's clock then runs that many samples per control sample
until the plan's touchdown, and the walk goes on in step with its contacts (event-based phase
switching, as walking controllers switch on contact detection).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

from .._validation import non_negative, positive
from ..errors import InvalidParameter, RobotModelError
from ..models.robot import Robot

__all__ = ["StepAdjustment", "SwingOffset", "capture_adjustment", "default_stepping", "resolve_stepping"]


def capture_adjustment(
    dcm_error: NDArray[np.float64], *, omega: float, remaining: float
) -> NDArray[np.float64]:
    """Δ = Δξ e^{ω τ} (2,): the landing shift that keeps the DCM on plan at touchdown, m."""
    return np.asarray(dcm_error, dtype=float) * math.exp(
        positive(omega, "omega") * non_negative(remaining, "remaining")
    )


@dataclass(frozen=True)
class StepAdjustment:
    """Bounds of the step adjustment, m (relative to the planned landing, stance sole frame)."""

    gain: float = 1.0
    """Fraction of the predicted landing shift that is applied forward (and backward, unless
    ``backward_gain``)."""
    backward_gain: float | None = None
    """The fraction applied backward, where the DCM is behind its plan and the landing moves back
    (None: ``gain``). A push forward is partly taken up by the stance sole's CoP before the swing
    foot lands, so less than the whole shift keeps the pushed step from overshooting; a DCM that
    falls behind (the robot leaning back) may need all of it."""
    final_gain: float | None = None
    """The fraction applied forward and backward on the plan's last step, after which no step
    finishes a correction (None: ``gain`` and ``backward_gain``)."""
    lateral_gain: float = 0.5
    """The same sideways, where the stance foot's rolling absorbs part of a push before the
    swing foot lands."""
    horizon: float = 0.0
    """Fraction of the time to touchdown over which the DCM error is predicted to grow, forward
    and backward (0: the current capture point, 1: the linear inverted pendulum to touchdown)."""
    lateral_horizon: float = 0.0
    """The same sideways."""
    dead_band: float = 0.01
    """|Δ| below this is no adjustment (and it is subtracted above it)."""
    forward: float = 0.08
    """Largest shift forward and backward."""
    outward: float = 0.08
    """Largest shift away from the stance foot."""
    inward: float = 0.02
    """Largest shift toward the stance foot; never closer than the soles' width plus ``gap``."""
    gap: float = 0.01
    """Smallest clearance between the soles' sides."""
    freeze: float = 0.1
    """The last fraction of the swing during which the landing point no longer changes."""
    speed: float = 0.5
    """Fastest change of the swing sole's offset forward and backward, m/s: a landing point that
    jumps is reached along a path, not in one sample (which kicks the robot)."""
    lateral_speed: float = 0.5
    """The same sideways."""
    steady_time: float = 2.0
    """Time constant, s, of the steady part of the DCM disturbance, which is not stepped on (0:
    step on all of it): a slope's or an encoder offset's constant DCM offset would shift every
    step, while the learnt CoM offset of the feedback law is what absorbs it."""
    catch_up: float = 0
    """When a swing sole bears weight before its plan's touchdown (past half its swing), the plan
    plays this many samples per control sample until it reaches that touchdown (a whole number;
    0 or 1: never): a foot pushed down early would otherwise walk on a plan that still has it in
    the air."""

    def __post_init__(self) -> None:
        for name in ("dead_band", "forward", "outward", "inward", "gap"):
            non_negative(getattr(self, name), f"step adjustment {name} (m)")
        non_negative(self.steady_time, "step adjustment steady_time (s)")
        positive(self.speed, "step adjustment speed (m/s)")
        positive(self.lateral_speed, "step adjustment lateral_speed (m/s)")
        non_negative(self.gain, "step adjustment gain")
        for name in ("backward_gain", "final_gain"):
            if getattr(self, name) is not None:
                non_negative(getattr(self, name), f"step adjustment {name}")
        non_negative(self.lateral_gain, "step adjustment lateral_gain")
        for name in ("horizon", "lateral_horizon"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise InvalidParameter(f"step adjustment {name} must be in [0, 1], got {getattr(self, name)}")
        catch_up = self.catch_up
        if isinstance(catch_up, bool) or not isinstance(catch_up, (int, float)) or catch_up not in range(11):
            raise InvalidParameter(
                f"step adjustment catch_up must be a whole number in [0, 10], got {catch_up!r}"
            )
        object.__setattr__(self, "catch_up", int(catch_up))
        if not 0.0 <= self.freeze < 1.0:
            raise InvalidParameter(f"step adjustment freeze must be in [0, 1), got {self.freeze}")

    @property
    def speeds(self) -> tuple[float, float]:
        """(`speed`, `lateral_speed`), m/s: the swing offset's limit forward and sideways."""
        return (self.speed, self.lateral_speed)

    def shift(
        self, dcm_error: NDArray[np.float64], *, omega: float, remaining: float, final: bool = False
    ) -> NDArray[np.float64]:
        """The landing shift before its bounds (2,), m: `capture_adjustment` of the DCM error (2,),
        in the stance sole's frame, over ``horizon`` (forward) and ``lateral_horizon`` (sideways) of the
        ``remaining`` time to touchdown (s), times ``gain`` (``backward_gain`` behind the plan,
        ``final_gain`` on the plan's ``final`` step) and ``lateral_gain``."""
        if final and self.final_gain is not None:
            gain = self.final_gain
        elif dcm_error[0] < 0.0 and self.backward_gain is not None:
            gain = self.backward_gain
        else:
            gain = self.gain
        return np.array(
            [
                gain * capture_adjustment(dcm_error[0], omega=omega, remaining=remaining * self.horizon),
                self.lateral_gain
                * capture_adjustment(dcm_error[1], omega=omega, remaining=remaining * self.lateral_horizon),
            ]
        )

    def bound(
        self,
        shift: NDArray[np.float64],
        *,
        stance: int,
        planned_landing: NDArray[np.float64],
        sole_width: float,
    ) -> NDArray[np.float64]:
        """The shift (2,) within the bounds; ``planned_landing`` (2,) is the other sole's planned
        position relative to the stance sole (its y is negative for a left stance)."""
        norm = math.sqrt(shift.dot(shift))
        if norm <= self.dead_band:
            return np.zeros(2)
        shift = shift * (1.0 - self.dead_band / norm)
        away = -1.0 if stance == 0 else 1.0  # the other foot's side in the stance sole frame
        x = min(max(float(shift[0]), -self.forward), self.forward)
        outward = min(max(away * float(shift[1]), -self.inward), self.outward)
        closest = sole_width + self.gap  # the sides of the soles stay apart
        outward = max(outward, closest - abs(planned_landing[1]))
        return np.array([x, away * outward])


class SwingOffset:
    """The offset o (2,) of the other sole's target relative to the stance sole, m (see above)."""

    def __init__(self) -> None:
        self.value = np.zeros(2)
        self._lift = np.zeros(2)
        self._target = np.zeros(2)
        self._previous = np.zeros(2)

    def reset(self) -> None:
        """Back to no offset, as at the start of a walk."""
        self.value[:] = 0.0
        self._lift[:] = 0.0
        self._target[:] = 0.0
        self._previous[:] = 0.0

    def switch(self, relative_yaw: float) -> None:
        """The support switched: the old stance sole, seen from the new one (whose heading is
        ``relative_yaw`` rad from the old one's), is at -o from its plan."""
        c, s = math.cos(relative_yaw), math.sin(relative_yaw)
        x, y = self.value
        self.value = -np.array([c * x + s * y, -s * x + c * y])
        self._target = self.value.copy()
        self._previous = self.value.copy()

    def lift_off(self) -> None:
        """A single support starts: the swing leaves from the current offset."""
        self._lift = self.value.copy()

    def update(
        self,
        *,
        progress: float | None,
        target: NDArray[np.float64],
        T: float,
        speed: tuple[float, float] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The offset now and its rate (2,) each: along a quintic from lift-off to ``target`` over
        a single support's ``progress`` τ in [0, 1), at most ``speed`` (forward, sideways) m/s
        (the change held inside that ellipse; None: no limit); held in double support
        (``progress`` None)."""
        self._previous = self.value.copy()
        if progress is not None:
            self._target = np.asarray(target, dtype=float)
            tau = min(max(progress, 0.0), 1.0)
            blend = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
            step = self._lift + blend * (self._target - self._lift) - self.value
            if speed is not None:  # in units of the forward speed: the ellipse is a circle there
                forward, sideways = speed
                scaled = step * np.array([1.0, forward / sideways])
                norm = math.sqrt(scaled.dot(scaled))
                if norm > forward * T:
                    step *= forward * T / norm
            self.value = self.value + step
        return self.value.copy(), (self.value - self._previous) / T


def default_stepping(robot: Robot) -> StepAdjustment | None:
    """The robot description's ``[walking] stepping``: `StepAdjustment()` for true, None for
    false or absent, and the `StepAdjustment` of a table's fields."""
    value = robot.walking.get("stepping", False)
    if not isinstance(value, Mapping):
        return StepAdjustment() if value else None
    names = [f.name for f in fields(StepAdjustment)]
    unknown = sorted(set(value) - set(names))
    if unknown:
        raise RobotModelError(
            f"{robot.name}: unknown [walking.stepping] field {', '.join(unknown)}; valid: {', '.join(names)}"
        )
    try:
        return StepAdjustment(**value)
    except InvalidParameter as error:
        raise RobotModelError(f"{robot.name}: [walking.stepping]: {error}") from None


def resolve_stepping(robot: Robot, stepping: StepAdjustment | bool | None) -> StepAdjustment | None:
    """The step adjustment to use: None the description's (`default_stepping`), False none,
    True the description's table if it has one and the default `StepAdjustment` if not, or the
    one given."""
    if stepping is None:
        return default_stepping(robot)
    if isinstance(stepping, bool):
        return (default_stepping(robot) or StepAdjustment()) if stepping else None
    if not isinstance(stepping, StepAdjustment):
        raise InvalidParameter(
            f"stepping must be a jacomp.walking.StepAdjustment, True, False or None, got {stepping!r}"
        )
    return stepping
