"""Joint limits in the online path: the command q_d, q̇_d stays within the robot's URDF limits.

Like the limits of Pink and mink, but for Jacobi Compensation's output: the correction q̇_c is
the only part the compensator chooses, so it is what gets limited. With the ``"scale"`` policy
the joints that would leave a limit are first taken out of the solution (their columns of J
zeroed and the inverse solved again, the clamping of Baerlocher and Boulic, 2004), so that one
joint at its stop does not freeze the others; then q̇_c is scaled by one factor s in [0, 1]
(its direction kept, as the Lyapunov limiter does), the largest s for which
q_d = q_t + Δq + T s q̇_c lies within the position limits and
q̇_d = q̇_t + s q̇_c within the velocity limits; where even s = 0 is outside (the precalculated
trajectory itself leaves them, or an earlier Δq does as q_t moves), q_d and q̇_d are clipped
and Δq follows, so that a command never leaves the limits. With ``"raise"`` a command that would
leave them raises `JointLimitExceeded`, and nothing changes.
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple, get_args

import numpy as np
from numpy.typing import NDArray

from ._validation import as_vector, is_float_array
from .errors import InvalidParameter, JointLimitExceeded
from .models.robot import Robot

__all__ = ["DEFAULT_LIMIT_POLICY", "JointLimits", "LimitPolicy", "Limited"]

REFERENCE_TOLERANCE = 1e-6
"""How far (rad, m) the precalculated q_t may be beyond a position limit before it is refused."""

LimitPolicy = Literal["scale", "raise"]
"""What `JointLimits` does with a command beyond a limit: scale the correction, or raise."""
DEFAULT_LIMIT_POLICY: LimitPolicy = "scale"
"""What the compensator does at a joint limit by default."""


class Limited(NamedTuple):
    """A correction within the limits."""

    v_c: NDArray[np.float64]
    """The limited correction velocity (n,), rad/s."""
    dq: NDArray[np.float64]
    """The new Δq (n,), rad."""
    q_d: NDArray[np.float64]
    v_d: NDArray[np.float64]
    scale: float
    """The factor applied to q̇_c (1: not limited)."""


class JointLimits:
    """Position and velocity limits of ``robot``'s joints (URDF), applied to each command.

    Joints without a position limit in the URDF (lower >= upper) or without a velocity limit
    (<= 0) are left free on that bound.
    """

    def __init__(self, robot: Robot, *, policy: LimitPolicy = DEFAULT_LIMIT_POLICY) -> None:
        if policy not in get_args(LimitPolicy):
            raise InvalidParameter(
                f"limit policy must be one of {', '.join(get_args(LimitPolicy))}, got {policy!r}"
            )
        self.policy = policy
        model = robot.model
        lower, upper = (
            model.lowerPositionLimit[robot.idx_q].copy(),
            model.upperPositionLimit[robot.idx_q].copy(),
        )
        inverted = lower > upper
        if inverted.any():
            bad = [f"{robot.joint_names[j]} ({lower[j]:g} > {upper[j]:g})" for j in np.flatnonzero(inverted)]
            raise InvalidParameter(
                f"{robot.name}: joint limits with lower > upper: {', '.join(bad)}; fix the URDF's <limit>"
            )
        free = ~(lower < upper)
        lower[free], upper[free] = -np.inf, np.inf
        velocity = model.velocityLimit[robot.idx_v].copy()
        velocity[~(velocity > 0)] = np.inf
        self.lower, self.upper, self.velocity = lower, upper, velocity
        self.joint_names = robot.joint_names
        self.robot_name = robot.name

    def check_robot(self, robot: Robot) -> None:
        """`InvalidParameter` unless these are the limits of ``robot`` (same name and joints)."""
        if self.robot_name != robot.name or tuple(self.joint_names) != tuple(robot.joint_names):
            raise InvalidParameter(
                f"limits: these are the joint limits of {self.robot_name} ({len(self.joint_names)} "
                f"joints), not of {robot.name} ({robot.n_joints} joints); build them with "
                f"JointLimits({robot.name})"
            )

    @classmethod
    def unbounded(cls, robot: Robot) -> JointLimits:
        """No limits at all: for studying the raw method (e.g. Sec. V's unreachable targets),
        never for a command sent to a robot."""
        limits = cls(robot)
        limits.lower[:], limits.upper[:], limits.velocity[:] = -np.inf, np.inf, np.inf
        return limits

    def check_reference(self, q_t: NDArray[np.float64]) -> None:
        """`JointLimitExceeded` if the precalculated q_t (n,) itself is beyond a position limit."""
        self._check_reference(self._joint_vector(q_t, "q_t"))

    def _check_reference(self, q_t: NDArray[np.float64]) -> None:
        """`check_reference` for a q_t (n,) already known to be a finite float vector."""
        outside = (q_t < self.lower - REFERENCE_TOLERANCE) | (q_t > self.upper + REFERENCE_TOLERANCE)
        if outside.any():
            j = int(np.flatnonzero(outside)[0])
            bound = self.lower[j] if q_t[j] < self.lower[j] else self.upper[j]
            raise JointLimitExceeded(self.joint_names[j], "reference position", float(q_t[j]), float(bound))

    def blocking(
        self,
        *,
        q_t: NDArray[np.float64],
        v_t: NDArray[np.float64],
        dq: NDArray[np.float64],
        v_c: NDArray[np.float64],
        T: float,
    ) -> NDArray[np.bool_]:
        """Joints (n,) whose command would leave a position or velocity limit."""
        q_d = q_t + dq + T * v_c
        return (q_d < self.lower) | (q_d > self.upper) | (np.abs(v_t + v_c) > self.velocity)

    def apply(
        self,
        *,
        q_t: NDArray[np.float64],
        v_t: NDArray[np.float64],
        dq: NDArray[np.float64],
        v_c: NDArray[np.float64],
        T: float,
    ) -> Limited:
        """The command for the correction ``v_c`` added to Δq (``dq``, before this sample)."""
        q_t, v_t = self._joint_vector(q_t, "q_t"), self._joint_vector(v_t, "v_t")
        dq, v_c = self._joint_vector(dq, "dq"), self._joint_vector(v_c, "v_c")
        return self._apply(q_t=q_t, v_t=v_t, dq=dq, v_c=v_c, T=T)

    def _apply(
        self,
        *,
        q_t: NDArray[np.float64],
        v_t: NDArray[np.float64],
        dq: NDArray[np.float64],
        v_c: NDArray[np.float64],
        T: float,
    ) -> Limited:
        """`apply` for arguments already known to be finite float vectors (n,): the compensator's
        step, which has checked them."""
        step = v_c * T
        moved = step + dq
        q_d = q_t + moved
        v_d = v_t + v_c
        inside = (q_d >= self.lower) & (q_d <= self.upper) & (np.abs(v_d) <= self.velocity)
        if inside.all():
            return Limited(v_c, moved, q_d, v_d, 1.0)
        base = q_t + dq  # q_d at s = 0
        if self.policy == "raise":
            self._raise(q_d, v_d)
        scale = 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            for bound, moving in ((self.upper - base, step > 0), (self.lower - base, step < 0)):
                ok = moving & (bound * np.sign(step) >= 0)  # the bound is ahead and reachable
                if ok.any():
                    scale = min(scale, float(np.min(bound[ok] / step[ok])))
            for bound, moving in ((self.velocity - v_t, v_c > 0), (-self.velocity - v_t, v_c < 0)):
                ok = moving & (bound * np.sign(v_c) >= 0)
                if ok.any():
                    scale = min(scale, float(np.min(bound[ok] / v_c[ok])))
        scale = max(0.0, scale)
        v_c = v_c * scale
        q_d = np.clip(base + T * v_c, self.lower, self.upper)  # clips only what s = 0 cannot fix
        v_d = np.clip(v_t + v_c, -self.velocity, self.velocity)
        return Limited(v_c, q_d - q_t, q_d, v_d, scale)

    def _joint_vector(self, value: NDArray[np.float64], name: str) -> NDArray[np.float64]:
        """``value`` itself when it is a finite float vector (n,) (the compensator's hot path),
        else a checked copy: `ShapeMismatch` or `NonFiniteValue` naming ``name``."""
        n = len(self.joint_names)
        if is_float_array(value, (n,)):
            with np.errstate(over="ignore", invalid="ignore"):
                if math.isfinite(value.dot(value)) or np.isfinite(value).all():
                    return value
        return as_vector(value, n, name)

    def _raise(self, q_d: NDArray[np.float64], v_d: NDArray[np.float64]) -> None:
        for j, name in enumerate(self.joint_names):
            if q_d[j] < self.lower[j] or q_d[j] > self.upper[j]:
                bound = self.lower[j] if q_d[j] < self.lower[j] else self.upper[j]
                raise JointLimitExceeded(name, "position", float(q_d[j]), float(bound))
            if abs(v_d[j]) > self.velocity[j]:
                raise JointLimitExceeded(name, "velocity", float(v_d[j]), float(self.velocity[j]))
