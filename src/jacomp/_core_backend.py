"""The C++ core (the ``jacomp-core`` package, module ``jacomp_core``) behind `jacomp.Compensator`.

``Compensator(..., backend="core")`` keeps its Python tasks, stack and limits as the description
of the problem and hands each step to the core: the same equations in C++ (docs/core.md), with
no allocation in the step. What stays in Python: the first step's target capture (the stack's
own kinematics, so that `Task.target` reads as on the Python path), and the error messages,
built from the core's status by the Python path's own checks, and the stack's J, rhs, x_err and
state, which the Python stack computes at the last step's q_a, q̇_a when they are read. Targets and
constraint velocities are read by the core at every sample, from the buffers that the tasks and
constraints write in place (a ``jacomp_core.Feed``, bound once); joint limits and limiter gains
are read once, at construction.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING, Literal, NoReturn

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import MAX_MAGNITUDE
from .damping import ManipulabilityDamping, SelectivelyDampedLS, SigmaMinDamping
from .errors import InvalidParameter, JacompError, JointLimitExceeded, NonFiniteValue, SingularJacobian
from .inverses import PseudoInverse, SRInverse
from .limits import JointLimits
from .tasks import ComTask, FrameTask, Task

if TYPE_CHECKING:  # the core is imported when a compensator asks for it: it may be missing
    import jacomp_core

    from .compensator import Compensator, Correction
    from .stack import TaskStack

_AXES = "xyz"
_INPUT_NAMES = ("q_t", "v_t", "q_a", "v_a")
_KINDS: tuple[Literal["position", "velocity", "reference position"], ...] = (
    "position",
    "velocity",
    "reference position",
)
"""JointLimitExceeded's kinds, indexed by the core's LimitKind."""

Inputs = tuple[ArrayLike, ArrayLike, ArrayLike, ArrayLike]
"""q_t, v_t, q_a, v_a as the caller passed them."""
Arrays = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
"""q_t, v_t, q_a, v_a as contiguous float64 vectors, what the core reads."""


class CoreBackend:
    """The core's compensator for a `jacomp.Compensator`, and the calls that keep them in step."""

    def __init__(self, compensator: Compensator) -> None:
        from .compensator import QUATERNION_TOLERANCE, Correction  # a cycle: it imports this module

        self._correction = Correction
        try:
            import jacomp_core as core
        except ImportError as exc:
            raise JacompError(
                f"backend='core' needs the jacomp-core package ({exc}); install it with "
                "`pip install --no-build-isolation ./cpp` in a jacomp checkout (docs/core.md)"
            ) from None
        self._core_module = core  # mypy keeps the module's own types on the attribute
        self._ok = core.Status.OK
        self._compensator = compensator
        robot, stack = compensator.robot, compensator._stack
        self._model = core.model_from_pinocchio(robot.model)  # the core keeps a reference to it
        self._tasks = [(task, self._task(task)) for task in stack.tasks]
        self._constraints = [(c, core.Constraint(self._task(c.task))) for c in stack.constraints]
        limiter, core_limiter = compensator.limiter, None
        if limiter is not None:
            n = robot.n_joints
            form = core.BoundForm.DERIVED if limiter.form == "derived" else core.BoundForm.PD
            core_limiter = core.LyapunovLimiter(
                np.broadcast_to(limiter.K_P, n).astype(float),
                np.broadcast_to(limiter.K_D, n).astype(float),
                form,
            )
        self.core = core.Compensator(
            self._model,
            [t for _, t in self._tasks],
            [c for _, c in self._constraints],
            self._inverse(compensator.inverse),
            self._limits(compensator.limits),
            core_limiter,
            T=compensator.T,
            posture_gain=compensator.posture_gain,
            support=self._support(stack.support),
            max_magnitude=MAX_MAGNITUDE,
            quaternion_tolerance=QUATERNION_TOLERANCE,
        )
        # the buffers the tasks and constraints write in place, read by the core before each step:
        # targets as vectors, and as placements (translation, R_d) for the tasks with rotation rows
        self._feed = core.Feed()
        for task, core_task in self._tasks:
            # (the core task of a FrameTask is always a core.FrameTask, by _task: for the types)
            if isinstance(task, FrameTask) and task.has_orientation and isinstance(core_task, core.FrameTask):
                linear = [int(r) for r in task.rows if r < 3]  # the rows list the position axes first
                self._feed.add_placement(core_task, task._x_d_rows, task._R_d, task._xdot_d, linear)
            else:
                self._feed.add_target(core_task, task._x_d_rows, task._xdot_d)
        for constraint, core_constraint in self._constraints:
            self._feed.add_velocity(core_constraint, constraint._c)
        # the core writes each correction here (step_into): q_d, v_d, Δq, q̇_c, x_err, q_a, v_a and
        # the three scalars
        n = robot.n_joints
        bounds = np.cumsum([0, n, n, n, n, stack.m_t, robot.nq, robot.nv])
        self._out = np.empty(int(bounds[-1]) + 3)
        self._slices = tuple(slice(int(a), int(b)) for a, b in itertools.pairwise(bounds))
        self._step_into = self.core.step_into  # bound once: the step is a few µs
        self._last: NDArray[np.float64] | None = None  # the copy of out of the last step, until read

    def _task(self, task: Task) -> jacomp_core.Task:
        rows = [int(r) for r in task.rows]
        if type(task) is ComTask:
            return self._core_module.ComTask("".join(_AXES[r] for r in rows), task.gain_p, task.gain_d)
        if type(task) is FrameTask:
            linear = "".join(_AXES[r] for r in rows if r < 3)
            angular = "".join(_AXES[r - 3] for r in rows if r >= 3)
            return self._core_module.FrameTask(
                self._model, task.frame, linear, angular, task.gain_p, task.gain_d
            )
        raise InvalidParameter(
            f"backend='core' computes FrameTask and ComTask, not {task!r}; use backend='python'"
        )

    def _inverse(self, inverse: object) -> jacomp_core.Inverse:
        core = self._core_module
        if type(inverse) is SRInverse:
            return core.SRInverse(inverse.k)
        if type(inverse) is PseudoInverse:
            return core.PseudoInverse(inverse.max_condition)
        if type(inverse) is ManipulabilityDamping:
            return core.ManipulabilityDamping(inverse.w0, inverse.k0)
        if type(inverse) is SigmaMinDamping:
            return core.SigmaMinDamping(inverse.epsilon, inverse.k_max)
        if type(inverse) is SelectivelyDampedLS:
            return core.SelectivelyDampedLS(inverse.T, inverse.gamma_max)
        raise InvalidParameter(
            f"backend='core' has no equivalent of the inverse {inverse!r}; use backend='python'"
        )

    def _limits(self, limits: JointLimits) -> jacomp_core.JointLimits:
        if type(limits) is not JointLimits:
            raise InvalidParameter(f"backend='core' takes jacomp.limits.JointLimits, not {limits!r}")
        policy = (
            self._core_module.LimitPolicy.SCALE
            if limits.policy == "scale"
            else self._core_module.LimitPolicy.RAISE
        )
        return self._core_module.JointLimits(limits.lower, limits.upper, limits.velocity, policy)

    def _support(self, frame: str | None) -> int:
        return -1 if frame is None else self._compensator.robot.frame_id(frame)

    @property
    def dq(self) -> NDArray[np.float64]:
        return self.core.dq

    @property
    def J(self) -> NDArray[np.float64]:
        return self.core.J

    def refresh(self, stack: TaskStack) -> None:
        """Bring the Python stack to the last step's measured state, if a step ran since (and
        its targets were not released since: they are captured at the next step's state)."""
        last, self._last = self._last, None
        if last is not None and stack.targets_ready:
            stack.update(last[self._slices[5]], last[self._slices[6]])

    def reset(self, dq: NDArray[np.float64]) -> None:
        self.core.reset(dq)

    def set_support(self, frame: str) -> None:
        self.core.set_support(self._support(frame))

    def step(self, q_t: ArrayLike, v_t: ArrayLike, q_a: ArrayLike, v_a: ArrayLike) -> Correction:
        """One sample on the core; the same result, and the same errors, as the Python path."""
        stack = self._compensator._stack
        capturing = not stack.targets_ready
        inputs: Inputs = (q_t, v_t, q_a, v_a)
        if capturing:  # the stack's own kinematics capture the targets, as on the Python path
            arrays = self._normalised(inputs)
            status = self.core.check(*arrays)
            if status != self._core_module.Status.OK:
                self._raise(status, arrays)
            stack.kinematics(arrays[2])
            stack.capture_targets()
            inputs = arrays
        try:
            # as given: the core reads float64 vectors without a copy and raises TypeError otherwise
            status = self._step_into(*inputs, self._out, self._feed)  # type: ignore[arg-type]
        except TypeError:  # not float64 vectors: convert as the Python path does, then again
            inputs = arrays = self._normalised(inputs)
            status = self._step_into(*arrays, self._out, self._feed)
        if status is not self._ok:
            if capturing:  # nothing may stay changed: targets captured by this call are released
                stack.release_targets()
            self._raise(status, inputs)
        self._last = out = self._out.copy()  # one copy; the correction's arrays are views of it
        condition, v_c_norm, scale = out[-3:].tolist()
        q_d, v_d, dq, v_c, x_err = self._slices[:5]
        return self._correction(out[q_d], out[v_d], out[dq], out[v_c], out[x_err], condition, v_c_norm, scale)

    def _normalised(self, inputs: Inputs) -> Arrays:
        compensator = self._compensator
        for name, value in zip(_INPUT_NAMES, inputs):
            if np.iscomplexobj(value):
                raise NonFiniteValue(f"{name}: complex values are not configurations or velocities")
        try:
            q_t, v_t, q_a, v_a = (np.asarray(x, dtype=np.float64) for x in inputs)
        except (TypeError, ValueError):  # strings, objects: named as the Python path names them
            compensator._raise_not_numbers(*inputs)
        if (q_t.shape, v_t.shape, q_a.shape, v_a.shape) != compensator._input_shapes:
            compensator._raise_shape_mismatch(q_t, v_t, q_a, v_a)
        contiguous = np.ascontiguousarray  # after the shape test: it makes 0-d arrays 1-d
        return contiguous(q_t), contiguous(v_t), contiguous(q_a), contiguous(v_a)

    def _raise(self, status: jacomp_core.Status, inputs: Inputs) -> NoReturn:
        """Raise the Python path's error for the core's failed status."""
        core, compensator = self._core_module, self._compensator
        if status == core.Status.SHAPE_MISMATCH:
            compensator._raise_shape_mismatch(*self._normalised(inputs))
        Status = core.Status
        checked = (Status.NON_FINITE_INPUT, Status.INPUT_OUT_OF_RANGE, Status.INVALID_QUATERNION)
        if status in checked or status == core.Status.NON_FINITE_RESULT:
            for buffer, value in zip(compensator._input_buffers, inputs):
                buffer[...] = value
            if status == core.Status.INVALID_QUATERNION:
                compensator._check_quaternion()
            if status in checked:
                compensator._raise_out_of_range()  # the Python path's message for its inputs
            compensator._raise_non_finite()
        failure = self.core.failure
        if status == core.Status.REFERENCE_BEYOND_LIMIT:
            compensator.limits.check_reference(np.asarray(inputs[0], dtype=np.float64))
        if status == core.Status.SINGULAR_JACOBIAN:
            raise SingularJacobian(failure.condition, failure.limit)
        if status in (core.Status.JOINT_LIMIT_EXCEEDED, core.Status.REFERENCE_BEYOND_LIMIT):
            joint = compensator.robot.joint_names[failure.joint]
            raise JointLimitExceeded(joint, _KINDS[failure.kind.value], failure.value, failure.limit)
        raise JacompError(f"the core failed with {status!r}")
