"""Foot damping: the ankles of the loaded soles yield so that the centre of pressure keeps off
the sole's edges.

A position-controlled ankle holds its angle whatever the ground says: a sole that lands tilted
(encoder offsets along the leg, an uneven floor) or a body that leans presses the sole onto an
edge, and the foot rolls on it. Foot damping control (Kajita et al., "Biped walking
stabilization based on linear inverted pendulum tracking", IROS 2010) turns the
ankle by an offset Δθ that integrates the error of the ankle torque measured by the F/T sensor
and returns to zero over T_r,

    Δθ̇ = (τ_m − τ_d) / D − Δθ / T_r,

here in the sole's frame, as a rotation of the sole relative to its shank (roll about the sole's
x, pitch about its y). For a sole bearing the normal force F with its centre of pressure at p
(sole frame, m), the torque error about the sole's centre is F (p − p_d), so

    Δθ̇_roll = F (p_y − p_d,y) / D − Δθ_roll / T_r,    Δθ̇_pitch = −F (p_x − p_d,x) / D − Δθ_pitch / T_r.

The desired centre of pressure p_d is the measured one kept inside `COP_REGION` of the sole
(about its centre): the ankle yields only as the centre of pressure nears an edge. Kajita's
p_d is the stabiliser's ZMP distributed over the feet; damping toward the plan's ZMP was
measured to fight the steady offset between a position-controlled Talos's centre of pressure
and its plan (20-50 mm) and made its falls more frequent (docs/walking.md, "Foot damping").

The offset is realised on the two joints nearest the sole (ankle roll, then pitch, in the legs
of biped17, Talos and the G1): Δq = A⁻¹ Δθ with A the x, y angular rows of the sole's Jacobian
(its own frame) for those two joints. It is added to the compensator's command, outside the
stack: the compensator's CoM and attitude tasks act on the commanded posture relative to the
stance sole, and would otherwise undo a yield that leans the model's body. Soles bearing less
than `jacomp.walking.landing.LOADED_RATIO` of the weight only return to zero.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import positive
from ..errors import NonFiniteValue, RobotModelError
from ..models.robot import FLOATING_BASE_NV, Robot
from ..trajectory.footsteps import SIDES

__all__ = ["COP_REGION", "MAX_YIELD", "RETURN_TIME", "FootDamping"]

COP_REGION = 0.6
"""Fraction of the sole's half-length and half-width, about its centre, inside which the centre
of pressure is left alone."""

RETURN_TIME = 0.2
"""T_r, s: the time constant with which Δθ returns to zero (Kajita et al. 2010 use 0.1-1 s)."""

MAX_YIELD = math.radians(6.0)
"""Largest |Δθ| per axis, rad."""


class FootDamping:
    """The ankle offsets Δθ (2 soles × roll, pitch), rad, and their joints (see the module)."""

    def __init__(self, robot: Robot, *, damping: float, T: float) -> None:
        if robot.sole_size is None:
            raise RobotModelError(f"{robot.name}: foot damping needs the [soles] size of its description")
        self.robot = robot
        self.damping = positive(damping, "foot_damping (D, N m s/rad)")
        self.T = positive(T, "T")
        self.value = np.zeros((2, 2))
        """Δθ per sole (left, right) × (roll, pitch), rad."""
        model = robot.model
        self._sole_ids = tuple(robot.frame_id(robot.frame(f"{side}_sole")) for side in SIDES)
        self._columns: list[NDArray[np.intp]] = []
        for side, frame in zip(SIDES, self._sole_ids):
            roll = model.frames[frame].parentJoint
            pitch = model.parents[roll]
            joints = (roll, pitch)
            if pitch == 0 or any(model.joints[j].nv != 1 for j in joints):
                raise RobotModelError(
                    f"{robot.name}: foot damping needs two one-axis joints above the {side} sole "
                    f"(ankle roll and pitch), found {', '.join(model.names[j] for j in joints)}"
                )
            self._columns.append(np.array([model.joints[j].idx_v for j in joints], dtype=np.intp))
        half = 0.5 * np.array(robot.sole_size)  # (length, width) / 2
        self._region = COP_REGION * half
        self._data = model.createData()
        self._q = robot.q0.copy()

    def reset(self) -> None:
        """Back to no offset, as at the start of a walk."""
        self.value[...] = 0.0

    def update(
        self, wrenches: NDArray[np.float64], normal: NDArray[np.float64], *, loaded: NDArray[np.bool_]
    ) -> NDArray[np.float64]:
        """Integrate one sample from the soles' F/T wrenches (2, 6), in their sole frames, with
        their normal forces (2,), N, on the ``loaded`` soles; the rate Δθ̇ (2, 2), rad/s."""
        rate = -self.value / RETURN_TIME
        (region_x, region_y), damping = self._region.tolist(), self.damping
        for i in (0, 1):  # in plain floats on the two soles
            if not loaded[i]:
                continue
            force = float(normal[i])
            x, y = -float(wrenches[i, 4]) / force, float(wrenches[i, 3]) / force  # CoP, sole frame
            error_x = force * (x - min(max(x, -region_x), region_x))
            error_y = force * (y - min(max(y, -region_y), region_y))
            rate[i, 0] += error_y / damping
            rate[i, 1] += -error_x / damping
        if not np.isfinite(rate).all():  # nothing changes: a NaN would reach the ankles' command
            bad = [SIDES[i] for i in (0, 1) if not np.isfinite(rate[i]).all()]
            raise NonFiniteValue(f"foot damping: the {' and '.join(bad)} sole's F/T wrench is not finite")
        before = self.value.copy()
        self.value = np.minimum(np.maximum(self.value + self.T * rate, -MAX_YIELD), MAX_YIELD)
        return (self.value - before) / self.T

    def joint_offsets(
        self, q_joints: NDArray[np.float64], rate: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Δq and its rate (n,) each for the current Δθ and ``rate`` (2, 2), at the joint
        positions ``q_joints`` (n,)."""
        model, data, q = self.robot.model, self._data, self._q
        q[self.robot.idx_q] = q_joints
        n = self.robot.nv - FLOATING_BASE_NV
        offsets, rates = np.zeros(n), np.zeros(n)
        if not self.value.any() and not rate.any():
            return offsets, rates
        pin.computeJointJacobians(model, data, q)
        jacobians = np.array(  # A (2, 2) per sole
            [
                pin.getFrameJacobian(model, data, frame, pin.LOCAL)[3:5, columns]
                for frame, columns in zip(self._sole_ids, self._columns)
            ]
        )
        solved = np.linalg.solve(jacobians, self.value[..., None])[..., 0]  # Δq per sole
        solved_rates = np.linalg.solve(jacobians, rate[..., None])[..., 0]
        for i, columns in enumerate(self._columns):
            joints = columns - FLOATING_BASE_NV
            offsets[joints], rates[joints] = solved[i], solved_rates[i]
        return offsets, rates
