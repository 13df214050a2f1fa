"""The C++ core (the ``jacomp-core`` package, module ``jacomp_core``) behind `jacomp.Compensator`.

``Compensator(..., backend="core")`` keeps its Python tasks, stack and limits as the description
of the problem and hands each step to the core: the same equations in C++ (docs/core.md), with
no allocation in the step. What stays in Python: the first step's target capture (the stack's
own kinematics, so that `Task.target` reads as on the Python path), and the error messages,
built from the core's status by the Python path's own checks. Targets and constraint velocities
are sent to the core at every sample; joint limits and limiter gains are read once, at
construction.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NoReturn

import numpy as np

from ._validation import MAX_MAGNITUDE
from .damping import ManipulabilityDamping, SelectivelyDampedLS, SigmaMinDamping
from .errors import InvalidParameter, JacompError, JointLimitExceeded, NonFiniteValue, SingularJacobian
from .inverses import PseudoInverse, SRInverse
from .limits import JointLimits
from .tasks import ComTask, FrameTask, Task

if TYPE_CHECKING:
    from .compensator import Compensator, Correction

_AXES = "xyz"
_INPUT_NAMES = ("q_t", "v_t", "q_a", "v_a")
_KINDS = ("position", "velocity", "reference position")


def _rotates(task: Task) -> bool:
    return isinstance(task, FrameTask) and task.has_orientation


def _load_core():
    try:
        import jacomp_core
    except ImportError as exc:
        raise JacompError(
            f"backend='core' needs the jacomp-core package ({exc}); install it with "
            "`pip install --no-build-isolation ./cpp` in a jacomp checkout (docs/core.md)"
        ) from None
    return jacomp_core


class CoreBackend:
    """The core's compensator for a `jacomp.Compensator`, and the calls that keep them in step."""

    def __init__(self, compensator: Compensator) -> None:
        from .compensator import QUATERNION_TOLERANCE, Correction  # a cycle: it imports this module

        self._correction = Correction
        core = self._core_module = _load_core()
        self._compensator = compensator
        robot, stack = compensator.robot, compensator.stack
        self._model = core.model_from_pinocchio(robot.model)  # the core keeps a reference to it
        self._tasks = [(task, self._task(task)) for task in stack.tasks]
        self._constraints = [(c, core.Constraint(self._task(c.task))) for c in stack.constraints]
        limiter = compensator.limiter
        if limiter is not None:
            n = robot.n_joints
            form = core.BoundForm.DERIVED if limiter.form == "derived" else core.BoundForm.PD
            limiter = core.LyapunovLimiter(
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
            limiter,
            T=compensator.T,
            posture_gain=compensator.posture_gain,
            support=self._support(stack.support),
            max_magnitude=MAX_MAGNITUDE,
            quaternion_tolerance=QUATERNION_TOLERANCE,
        )
        self._targets = [
            (task, core_task, [int(r) for r in task.rows if r < 3] if _rotates(task) else None)
            for task, core_task in self._tasks
        ]
        self._translation = np.zeros(3)

    def _task(self, task: Task):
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

    def _inverse(self, inverse: object):
        core = self._core_module
        kind = type(inverse)
        if kind is SRInverse:
            return core.SRInverse(inverse.k)
        if kind is PseudoInverse:
            return core.PseudoInverse(inverse.max_condition)
        if kind is ManipulabilityDamping:
            return core.ManipulabilityDamping(inverse.w0, inverse.k0)
        if kind is SigmaMinDamping:
            return core.SigmaMinDamping(inverse.epsilon, inverse.k_max)
        if kind is SelectivelyDampedLS:
            return core.SelectivelyDampedLS(inverse.T, inverse.gamma_max)
        raise InvalidParameter(
            f"backend='core' has no equivalent of the inverse {inverse!r}; use backend='python'"
        )

    def _limits(self, limits: JointLimits):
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
    def dq(self) -> np.ndarray:
        return self.core.dq

    @property
    def J(self) -> np.ndarray:
        return self.core.J

    def reset(self, dq: np.ndarray) -> None:
        self.core.reset(dq)

    def set_support(self, frame: str) -> None:
        self.core.set_support(self._support(frame))

    def step(self, q_t: object, v_t: object, q_a: object, v_a: object) -> Correction:
        """One sample on the core; the same result, and the same errors, as the Python path."""
        compensator = self._compensator
        stack = compensator.stack
        capturing = not stack.targets_ready
        inputs = (q_t, v_t, q_a, v_a)
        if capturing:  # the stack's own kinematics capture the targets, as on the Python path
            inputs = self._normalised(inputs)
            status = self.core.check(*inputs)
            if status != self._core_module.Status.OK:
                self._raise(status, inputs)
            stack.kinematics(inputs[2])
            stack.capture_targets()
        self._send()
        try:
            result = self.core.step_into(*inputs, self._correction)
        except TypeError:  # not float64 vectors: convert as the Python path does, then again
            inputs = self._normalised(inputs)
            result = self.core.step_into(*inputs, self._correction)
        if type(result) is self._correction:
            return result
        if capturing:  # nothing may stay changed: targets captured by this call are released
            stack.release_targets()
        self._raise(result, inputs)

    def _send(self) -> None:
        """Targets and constraint velocities to the core. The tasks write them in place (their
        buffers, bound once, are what the Python stack's writers read too), so every sample sends
        them: a few copies, cheaper than comparing."""
        for task, core_task, linear in self._targets:
            if linear is None:
                core_task.set_target(task._x_d_rows, task._xdot_d)
            else:  # rows with rotation: the target is a placement (translation, R_d)
                translation = self._translation
                translation[linear] = task._x_d_rows[: len(linear)]
                core_task.set_target_placement(task.target_rotation, translation, task._xdot_d)
        for constraint, core_constraint in self._constraints:
            core_constraint.set_velocity(constraint._c)

    def _normalised(self, inputs: tuple) -> tuple:
        compensator = self._compensator
        for name, value in zip(_INPUT_NAMES, inputs):
            if np.iscomplexobj(value):
                raise NonFiniteValue(f"{name}: complex values are not configurations or velocities")
        arrays = tuple(np.asarray(x, dtype=np.float64) for x in inputs)
        if tuple(a.shape for a in arrays) != compensator._input_shapes:
            compensator._raise_shape_mismatch(*arrays)
        return tuple(np.ascontiguousarray(a) for a in arrays)

    def _raise(self, status: object, inputs: tuple) -> NoReturn:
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
