"""The Jacobi Compensation loop (Figs. 1 and 5): q_d = q_t + Δq, with Δq = ∫ J^#(q_a) ẋ dt."""

from __future__ import annotations

import functools
import importlib
import itertools
import math
from collections.abc import Sequence
from typing import Literal, NamedTuple, NoReturn, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._core_backend import CoreBackend
from ._validation import (
    MAX_GAIN_D,
    MAX_MAGNITUDE,
    MAX_PERIOD,
    as_vector,
    check_finite,
    is_float_array,
    non_negative,
    positive,
)
from .errors import InvalidParameter, JacompError, NonFiniteValue, ShapeMismatch
from .inverses import Inverse, SRInverse
from .limiter import LyapunovLimiter
from .limits import JointLimits
from .models.robot import Robot
from .stack import TaskStack
from .state import RobotState
from .tasks import Constraint, Task

__all__ = ["BACKENDS", "DEFAULT_T", "Backend", "Compensator", "Correction", "default_backend"]

DEFAULT_T = 0.004
"""Sample period T of the compensation loop in seconds: the paper's 4 ms (Sec. IV-A)."""

_INPUT_NAMES = ("q_t", "v_t", "q_a", "v_a")

QUATERNION_TOLERANCE = 1e-3
"""How far from 1 the norm of a measured base quaternion may be: an estimator's rounding, not a
zero or unnormalised quaternion, which would be a rotation of another size."""

Backend = Literal["python", "core"]
"""Where the step runs: this module (the reference) or the C++ core (``jacomp_core``, docs/core.md)."""
BACKENDS: tuple[Backend, ...] = get_args(Backend)
"""Every `Backend`."""


@functools.cache
def default_backend() -> Backend:
    """The default backend: ``"core"`` where the ``jacomp_core`` module is installed (the same
    results to 1e-12, faster), else ``"python"``."""
    try:
        importlib.import_module("jacomp_core")
    except ImportError:
        return "python"
    return "core"


class Correction(NamedTuple):
    """One compensator sample: the command and its diagnostics (arrays are copies)."""

    q_d: NDArray[np.float64]
    """Desired joint positions q_t + Δq (n,), rad."""
    v_d: NDArray[np.float64]
    """Desired joint velocities q̇_t + q̇_c (n,), rad/s."""
    dq: NDArray[np.float64]
    """Accumulated correction Δq (n,), rad."""
    v_c: NDArray[np.float64]
    """Correction velocity q̇_c = J^#(q_a) [ẋ_c; c] (n,), eq. (2), rad/s."""
    x_err: NDArray[np.float64]
    """Task errors Δx_c = x_d - x_a (m_t,), in the order of `Compensator.labels`."""
    condition: float
    """Estimated cond(J J^T + k I) of the stacked Jacobian at q_a (see `jacomp.inverses`)."""
    v_c_norm: float
    """‖q̇_c‖_2, rad/s."""
    scale: float = 1.0
    """Factor applied to q̇_c by the Lyapunov limiter and the joint limits (1: none)."""


class Compensator:
    """Jacobi Compensation of a precalculated joint trajectory (Sec. II, Fig. 1).

    At each sample of period ``T`` it takes the precalculated q_t, q̇_t (n,) and the measured
    state q_a (nq,), q̇_a (nv,) in Pinocchio's layout, and returns q_d = q_t + Δq and
    q̇_d = q̇_t + q̇_c, where q̇_c = J^#(q_a) [ẋ_c; c] and Δq integrates q̇_c (forward Euler).
    Joint vectors (n,) follow ``robot.joint_names``. For a floating base only the joints are
    corrected; the base follows from the held ``support`` frame (see `jacomp.stack`).

    ``posture_gain`` (1/s, default 0: off) adds a secondary task in the null space of the stack
    that pulls Δq back toward zero, q_d toward q_t (the posture task of Pink and mink):
    q̇_c = u + J^#(ẋ - J u) with u = -posture_gain Δq, so that over a long walk Δq stays bounded
    while the tasks and constraints are served first. ``limiter`` (a
    `jacomp.limiter.LyapunovLimiter`) scales q̇_c so that the Lyapunov bound of eq. (14) holds.
    ``limits`` (default: `jacomp.limits.JointLimits` of the robot, policy ``"scale"``) keeps
    every command q_d, q̇_d within the URDF's position and velocity limits. Inputs are checked
    before any state changes; NaN or Inf in any input or result raises `NonFiniteValue` and
    leaves Δq unchanged.

    ``backend="core"`` runs the step in the C++ core (same results to 1e-12, same errors; see
    `jacomp._core_backend` for what it reads when), ``"python"`` in this module, the reference.
    The default, None, is `default_backend` where the core computes every part of the problem
    (`FrameTask`, `ComTask`, the built-in inverses, `JointLimits`) and the reference otherwise;
    ``backend`` says which runs.
    """

    def __init__(
        self,
        robot: Robot,
        tasks: Sequence[Task],
        constraints: Sequence[Constraint] = (),
        *,
        T: float = DEFAULT_T,
        inverse: Inverse | None = None,
        support: str | None = None,
        limiter: LyapunovLimiter | None = None,
        posture_gain: float = 0.0,
        limits: JointLimits | None = None,
        backend: Backend | None = None,
    ) -> None:
        self.T = positive(T, "T (sample period, s)", high=MAX_PERIOD)
        self.posture_gain = non_negative(posture_gain, "posture_gain (1/s)", high=MAX_GAIN_D)
        self.limits = JointLimits(robot) if limits is None else limits
        self.limits.check_robot(robot)
        self.robot = robot
        self._stack = TaskStack(robot, tasks, constraints, support=support)
        self.inverse: Inverse = SRInverse() if inverse is None else inverse
        if limiter is not None:
            limiter.check(robot.n_joints)
        self.limiter = limiter
        n = robot.n_joints
        self._n = n
        self._dq = np.zeros(n)
        # the inputs are copied into one buffer, so that one call tests them all
        self._inputs = np.zeros(2 * n + robot.nq + robot.nv)
        bounds = np.cumsum([0, n, n, robot.nq, robot.nv])
        self._input_buffers = tuple(self._inputs[a:b] for a, b in itertools.pairwise(bounds))
        self._q_t, self._v_t, self._q_a, self._v_a = self._input_buffers
        self._input_shapes = tuple(x.shape for x in self._input_buffers)
        if backend is not None and backend not in BACKENDS:
            choices = ", ".join(map(repr, BACKENDS))
            raise InvalidParameter(f"backend must be one of {choices} or None, got {backend!r}")
        self._core: CoreBackend | None = None
        if backend == "core" or (backend is None and default_backend() == "core"):
            try:
                self._core = CoreBackend(self)
            except InvalidParameter:  # a part the core does not compute: the reference runs it
                if backend == "core":
                    raise
        self.backend: Backend = "python" if self._core is None else "core"
        """Where the step runs: ``"python"`` or ``"core"``."""

    @property
    def stack(self) -> TaskStack:
        """The task stack: its J, rhs, x_err and state are those of the last step's q_a, q̇_a (after
        a step on the core, the Python stack computes them when first read, with the targets of
        that moment: equal to the core's to 1e-12 unless a target was set since)."""
        if self._core is not None:
            self._core.refresh(self._stack)
        return self._stack

    @property
    def labels(self) -> tuple[str, ...]:
        """Names of the task rows, e.g. ``("foot_x", "foot_y")``."""
        return self._stack.labels

    @property
    def state(self) -> RobotState:
        """The measured state (q_a, q̇_a) of the last step and the kinematics at it."""
        return self.stack.state

    @property
    def tasks(self) -> tuple[Task, ...]:
        """The tasks x_c of the stack, in the order of their rows."""
        return self._stack.tasks

    @property
    def constraints(self) -> tuple[Constraint, ...]:
        """The constraints J_c q̇ = c of the stack, after the tasks' rows."""
        return self._stack.constraints

    @property
    def dq(self) -> NDArray[np.float64]:
        """The accumulated correction Δq (n,), rad (m for a prismatic joint), a copy."""
        return self._dq.copy() if self._core is None else self._core.dq

    @property
    def support(self) -> str | None:
        """The support frame held by the ground (floating base), or None for a fixed base."""
        return self._stack.support

    def set_support(self, frame: str) -> None:
        """Switch the support frame (floating base), e.g. at a change of stance foot."""
        self.stack.set_support(frame)
        if self._core is not None:
            self._core.set_support(frame)

    def reset(self, dq: ArrayLike | None = None) -> None:
        """Restart: Δq := 0 (or ``dq``); tasks without a user target capture it again."""
        new_dq = np.zeros(self._n) if dq is None else as_vector(dq, self._n, "dq", bound=MAX_MAGNITUDE)
        self.stack.release_targets()
        self._dq = new_dq
        if self._core is not None:
            self._core.reset(new_dq)

    def singular_values(self) -> NDArray[np.float64]:
        """Singular values of the stacked joint-space J at the last step, decreasing (m,)."""
        jacobian = self._stack.J if self._core is None else self._core.J
        return np.linalg.svd(jacobian, compute_uv=False).astype(np.float64, copy=False)

    def step(self, *, q_t: ArrayLike, v_t: ArrayLike, q_a: ArrayLike, v_a: ArrayLike) -> Correction:
        """One sample: the command (q_d, q̇_d) for the precalculated and measured state."""
        if self._core is not None:
            return self._core.step(q_t, v_t, q_a, v_a)
        for name, value in zip(_INPUT_NAMES, (q_t, v_t, q_a, v_a)):
            if not is_float_array(value) and np.iscomplexobj(value):
                raise NonFiniteValue(f"{name}: complex values are not configurations or velocities")
        try:
            qt, vt = np.asarray(q_t, dtype=np.float64), np.asarray(v_t, dtype=np.float64)
            qa, va = np.asarray(q_a, dtype=np.float64), np.asarray(v_a, dtype=np.float64)
        except (TypeError, ValueError):
            self._raise_not_numbers(q_t, v_t, q_a, v_a)
        if (qt.shape, vt.shape, qa.shape, va.shape) != self._input_shapes:  # one test for all
            self._raise_shape_mismatch(qt, vt, qa, va)
        self._q_t[...], self._v_t[...], self._q_a[...], self._v_a[...] = qt, vt, qa, va
        if not _all_bounded(self._inputs):  # one test for all the inputs, in one buffer
            self._raise_out_of_range()
        if self.robot.floating_base:
            self._check_quaternion()
        self.limits._check_reference(self._q_t)  # the inputs are finite: checked above
        stack = self._stack
        capturing = not stack.targets_ready
        try:
            q_d, v_d, dq, v_c, solution, scale = self._correction()
        except JacompError:
            if capturing:  # nothing may stay changed: targets captured by this call are released
                stack.release_targets()
            raise
        self._dq = dq
        return Correction(
            q_d,
            v_d,
            dq.copy(),
            v_c,
            stack.x_err.copy(),
            solution.condition,
            math.sqrt(v_c.dot(v_c)),
            scale,
        )

    def _correction(self) -> tuple:
        """q_d, v_d, Δq, q̇_c, the inverse's solution and the limiter's scale, from the inputs."""
        stack = self._stack
        stack.update(self._q_a, self._v_a)
        solution, v_c = self._solve(stack.J)
        limits = self.limits
        if limits.policy == "scale":  # joints at a stop leave the solution, the others make up for them
            blocked = limits.blocking(q_t=self._q_t, v_t=self._v_t, dq=self._dq, v_c=v_c, T=self.T)
            if blocked.any() and not blocked.all():
                jacobian = stack.J.copy()
                jacobian[:, blocked] = 0.0
                solution, v_c = self._solve(jacobian, frozen=blocked)
        scale = 1.0
        if self.limiter is not None:  # Sec. IV-B: alter the posture slowly enough for eq. (14)
            state = stack.state
            q_e = self._q_t + self._dq - state.q_joints
            scale = self.limiter.scale(v_c, q_e=q_e, v_a=state.v_joints, v_t=self._v_t)
            v_c = v_c * scale
        if not _all_finite(v_c):
            self._raise_non_finite()
        limited = self.limits._apply(q_t=self._q_t, v_t=self._v_t, dq=self._dq, v_c=v_c, T=self.T)
        return limited.q_d, limited.v_d, limited.dq, limited.v_c, solution, scale * limited.scale

    def _solve(self, jacobian: NDArray[np.float64], frozen: NDArray[np.bool_] | None = None) -> tuple:
        """The inverse's solution for the stack's rhs and q̇_c with the posture task (eq. 2/16)."""
        rhs = self._stack.rhs
        if not self.posture_gain:
            solution = self.inverse.solve(jacobian, rhs)
            return solution, solution.v
        posture = self._dq * -self.posture_gain  # the posture task in the null space: u + J^#(rhs - J u)
        if frozen is not None:
            posture[frozen] = 0.0
        solution = self.inverse.solve(jacobian, rhs - jacobian @ posture)
        return solution, solution.v + posture

    def _check_quaternion(self) -> None:
        """`InvalidParameter` for a measured base quaternion (in the q_a buffer) of norm not 1."""
        quaternion = self._q_a[3:7]
        norm = math.sqrt(quaternion.dot(quaternion))
        if abs(norm - 1.0) > QUATERNION_TOLERANCE:
            raise InvalidParameter(
                f"q_a: the base quaternion (qx qy qz qw) = {quaternion.tolist()} has norm "
                f"{norm:.6g}, not 1 within {QUATERNION_TOLERANCE:g}; Δq unchanged"
            )

    def _raise_shape_mismatch(self, *inputs: NDArray[np.float64]) -> None:
        for name, array, out in zip(_INPUT_NAMES, inputs, self._input_buffers):
            if array.shape != out.shape:
                raise ShapeMismatch(f"{name}: expected {out.size} values, got shape {array.shape}")

    def _raise_not_numbers(self, *inputs: ArrayLike) -> NoReturn:
        for name, value in zip(_INPUT_NAMES, inputs):
            try:
                np.asarray(value, dtype=np.float64)
            except (TypeError, ValueError):
                raise ShapeMismatch(f"{name}: expected a vector of numbers, got {value!r}") from None
        raise ShapeMismatch("q_t, v_t, q_a, v_a: expected vectors of numbers")

    def _raise_out_of_range(self) -> None:
        for name, array in zip(_INPUT_NAMES, self._input_buffers):
            check_finite(array, name)  # NaN, Inf: names the input and the index
        self.limits.check_reference(self._q_t)  # a q_t beyond a limit names the joint
        for name, array in zip(_INPUT_NAMES, self._input_buffers):
            check_finite(array, name, bound=MAX_MAGNITUDE)
        raise NonFiniteValue("the inputs overflow to a non-finite value; Δq unchanged")

    def _raise_non_finite(self) -> None:
        for name, array in zip(_INPUT_NAMES, self._input_buffers):
            bad = np.flatnonzero(~np.isfinite(array))
            if bad.size:
                raise NonFiniteValue(f"{name}: NaN or Inf at index {bad.tolist()}; Δq unchanged")
        raise NonFiniteValue("the inputs or the correction overflow to a non-finite value; Δq unchanged")


def _all_bounded(array: NDArray[np.float64]) -> bool:
    """Every |x_i| <= MAX_MAGNITUDE (so finite): x·x <= MAX² proves it in one BLAS call; when
    it does not, each entry decides."""
    with np.errstate(over="ignore", invalid="ignore"):
        if array.dot(array) <= MAX_MAGNITUDE * MAX_MAGNITUDE:
            return True
        return bool((np.abs(array) <= MAX_MAGNITUDE).all())


def _all_finite(array: NDArray[np.float64]) -> bool:
    """No NaN or Inf in ``array``: x·x is finite only if every x_i is, and one BLAS call is cheaper
    than np.isfinite(array).all(); when it is not (or overflows), np.isfinite decides."""
    with np.errstate(over="ignore"):
        return math.isfinite(array.dot(array)) or bool(np.isfinite(array).all())
