"""The task base class: a task coordinate x_c in selected axes with its target and gains (Sec. II)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from itertools import pairwise

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import MAX_GAIN_D, MAX_GAIN_P, MAX_MAGNITUDE, as_gain, as_vector
from ..models.robot import Robot
from ..state import Kinematics

__all__ = ["DEFAULT_GAIN_D", "DEFAULT_GAIN_P", "Task"]

Writer = Callable[[], None]
"""A function, bound once to a Pinocchio data and to output rows, that fills them at each sample."""

DEFAULT_GAIN_P = 5.0
"""Γ_P in 1/s: settles scara4 to 1 mm in about 1.1 s under the default PD gains (README, Gains)."""

DEFAULT_GAIN_D = 0.1
"""Γ_D (dimensionless): damps the task velocity; raises scara4's oscillation onset by ~30 %."""


class Task(ABC):
    """A task coordinate x_c(q) in selected Cartesian axes (rows), eq. (1).

    The contract: a task declares the `kinematics` it reads, and fills its rows of the stack,
    its Jacobian J (m, nv), its error Δx_c = x_d - x_a (m,) and its target velocity ẋ_d (m,),
    through the `writer` it binds once to the state's Pinocchio data (`jacomp.state.RobotState`).
    A new task type implements `value` and `jacobian` (and `kinematics` when it reads frames or
    the CoM); `jacobian_writer` and `error_writer` may be specialised for speed. The correction
    velocity ẋ_c = Γ_P Δx_c + Γ_D (ẋ_d - ẋ_a) (Sec. II) is assembled by the stack. Without a
    target the task holds the value measured at the compensator's first step.
    """

    full_dim: int = 3
    """Number of coordinates of the task point (3 for a position, 6 for a pose)."""

    def __init__(
        self,
        robot: Robot,
        *,
        rows: tuple[int, ...],
        name: str,
        labels: tuple[str, ...],
        gain_p: ArrayLike,
        gain_d: ArrayLike,
    ) -> None:
        self.robot = robot
        self.name = name
        self.rows = np.array(rows, dtype=np.intp)
        self._row_index = row_index(rows)
        self.labels = labels
        self.gain_p = as_gain(gain_p, self.dim, f"{name}: gain_p (Gamma_P)", high=MAX_GAIN_P)
        self.gain_d = as_gain(gain_d, self.dim, f"{name}: gain_d (Gamma_D)", allow_zero=True, high=MAX_GAIN_D)
        self.gain_p.flags.writeable = False
        self.gain_d.flags.writeable = False
        self._x_d = np.zeros(self.full_dim)  # all coordinates of x_d
        self._x_d_rows = np.zeros(self.dim)  # x_d in the selected rows (m,), written in place
        self._xdot_d = np.zeros(self.dim)  # ẋ_d (m,), written in place
        self.has_target = False
        """True once x_d is set or captured."""
        self.holds_measured = True

    @property
    def dim(self) -> int:
        """Number of rows m of this task."""
        return len(self.rows)

    @property
    def kinematics(self) -> Kinematics:
        """What the task reads from the state's data: by default every frame placement."""
        return Kinematics(frames=None)

    @property
    def target(self) -> NDArray[np.float64] | None:
        """x_d in the selected axes (m,), or None until set or captured."""
        return self._x_d_rows.copy() if self.has_target else None

    @property
    def xdot_d(self) -> NDArray[np.float64]:
        """ẋ_d in the selected axes (m,), m/s or rad/s, zero unless set (read-only)."""
        view = self._xdot_d.view()
        view.flags.writeable = False
        return view

    def set_target(self, x_d: ArrayLike, xdot_d: ArrayLike | None = None) -> None:
        """Set x_d (m,) and optionally ẋ_d (m,) in the selected axes, world frame, metres."""
        x_sel = as_vector(x_d, self.dim, f"{self.name}: target", bound=MAX_MAGNITUDE)
        xdot = (
            np.zeros(self.dim)
            if xdot_d is None
            else as_vector(xdot_d, self.dim, f"{self.name}: target velocity", bound=MAX_MAGNITUDE)
        )
        if not self.has_target:
            self._x_d[...] = 0.0
        self._x_d[self.rows] = x_sel
        self._x_d_rows[...] = x_sel
        self._xdot_d[...] = xdot
        self.has_target, self.holds_measured = True, False

    def capture_target(self, data: pin.Data) -> None:
        """Hold the current value: x_d := x_a (used at the first step when no target was set)."""
        self._x_d[...] = self.value(data)
        self._x_d_rows[...] = self._x_d[self.rows]
        self._xdot_d[...] = 0.0
        self.has_target = True

    def release_target(self) -> None:
        """Forget a captured target so that the next first step captures it again."""
        if self.holds_measured:
            self.has_target = False

    @abstractmethod
    def value(self, data: pin.Data) -> NDArray[np.float64]:
        """All coordinates of the task point (full_dim,), world frame."""

    @abstractmethod
    def jacobian(self, data: pin.Data) -> NDArray[np.float64]:
        """J (m, nv) of the selected coordinates, world-aligned, in Pinocchio's v."""

    def error(self, data: pin.Data) -> NDArray[np.float64]:
        """Δx_c = x_d - x_a (m,) in the selected axes: m for positions, rad for rotations."""
        return self._x_d_rows - self.value(data)[self._row_index]

    def writers(
        self,
        data: pin.Data,
        *,
        jacobian: NDArray[np.float64],
        error: NDArray[np.float64],
        velocity: NDArray[np.float64] | None = None,
    ) -> tuple[Writer, ...]:
        """Bind the task's rows of the stack once: called at each sample, the writers fill J
        (m, nv) into ``jacobian``, Δx_c (m,) into ``error`` and, when given, ẋ_d (m,) into
        ``velocity`` (the stack calls them in one flat loop: no call per task)."""
        writers = (self.jacobian_writer(data, jacobian), self.error_writer(data, error))
        return writers if velocity is None else (*writers, copier(self._xdot_d, velocity))

    def jacobian_writer(self, data: pin.Data, out: NDArray[np.float64]) -> Writer:
        """For the stack's hot loop: a function writing `jacobian` at ``data`` into ``out`` (m, nv).

        Subclasses may bind views into ``data`` here once (Pinocchio updates them in place).
        """

        def write() -> None:
            out[...] = self.jacobian(data)

        return write

    def error_writer(self, data: pin.Data, out: NDArray[np.float64]) -> Writer:
        """For the stack's hot loop: a function writing `error` at ``data`` into ``out`` (m,)."""

        def write() -> None:
            out[...] = self.error(data)

        return write

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, rows={self.labels})"


def copier(source: NDArray[np.float64], out: NDArray[np.float64]) -> Writer:
    """A writer copying ``source`` (updated in place by its owner) into ``out``."""

    def write() -> None:
        np.copyto(out, source)

    return write


def row_index(rows: tuple[int, ...]) -> slice | NDArray[np.intp]:
    """``rows`` as a slice when evenly spaced, else as an index array.

    Indexing with a slice gives a view and costs a fraction of indexing with an array.
    """
    if len(rows) == 1:
        return slice(rows[0], rows[0] + 1)
    step = rows[1] - rows[0] if len(rows) > 1 else 0
    if step == 0 or any(b - a != step for a, b in pairwise(rows)):
        return np.array(rows, dtype=np.intp)
    stop = rows[-1] + step
    return slice(rows[0], stop if stop >= 0 else None, step)
