"""The task base class: a task coordinate x_c in selected axes with its target and gains (Sec. II)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from itertools import pairwise

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_gain, as_vector
from ..models.robot import Robot

__all__ = ["DEFAULT_GAIN_D", "DEFAULT_GAIN_P", "Task"]

Writer = Callable[[], None]
"""A function, bound once to a Pinocchio data and an output array, that fills the output."""

DEFAULT_GAIN_P = 5.0
"""Γ_P in 1/s: settles scara4 to 1 mm in about 1.1 s under the default PD gains (README, Gains)."""

DEFAULT_GAIN_D = 0.1
"""Γ_D (dimensionless): damps the task velocity; raises scara4's oscillation onset by ~30 %."""


class Task(ABC):
    """A task coordinate x_c(q) in selected Cartesian axes (rows), eq. (1).

    A task has two duties, its error Δx_c = x_d - x_a and its Jacobian J (rows, nv), both
    evaluated on a Pinocchio ``data`` on which the stack has run the kinematics. The
    correction velocity is ẋ_c = Γ_P Δx_c + Γ_D Δẋ_c (Sec. II); the stack assembles it.
    Without a target the task holds the value measured at the compensator's first step.
    """

    full_dim: int = 3
    needs_frames: bool = False
    needs_com: bool = False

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
        self.gain_p = as_gain(gain_p, self.dim, f"{name}: gain_p (Gamma_P)")
        self.gain_d = as_gain(gain_d, self.dim, f"{name}: gain_d (Gamma_D)", allow_zero=True)
        self.gain_p.flags.writeable = False
        self.gain_d.flags.writeable = False
        self._x_d = np.zeros(self.full_dim)  # all coordinates of x_d
        self.x_d_rows = np.zeros(self.dim)  # x_d in the selected rows (m,), written in place
        self.xdot_d = np.zeros(self.dim)
        self.has_target = False
        """True once x_d is set or captured."""
        self.holds_measured = True

    @property
    def dim(self) -> int:
        """Number of rows m of this task."""
        return len(self.rows)

    @property
    def frame_ids(self) -> tuple[int, ...] | None:
        """Frames whose placements (``data.oMf``) the task reads: None for all, () for none."""
        return None if self.needs_frames else ()

    @property
    def target(self) -> NDArray[np.float64] | None:
        """x_d in the selected axes (m,), or None until set or captured."""
        return self.x_d_rows.copy() if self.has_target else None

    def set_target(self, x_d: ArrayLike, xdot_d: ArrayLike | None = None) -> None:
        """Set x_d (m,) and optionally ẋ_d (m,) in the selected axes, world frame, metres."""
        x_sel = as_vector(x_d, self.dim, f"{self.name}: target")
        xdot = (
            np.zeros(self.dim)
            if xdot_d is None
            else as_vector(xdot_d, self.dim, f"{self.name}: target velocity")
        )
        if not self.has_target:
            self._x_d[...] = 0.0
        self._x_d[self.rows] = x_sel
        self.x_d_rows[...] = x_sel
        self.xdot_d = xdot
        self.has_target, self.holds_measured = True, False

    def capture_target(self, data: pin.Data) -> None:
        """Hold the current value: x_d := x_a (used at the first step when no target was set)."""
        self._x_d[...] = self.value(data)
        self.x_d_rows[...] = self._x_d[self.rows]
        self.xdot_d = np.zeros(self.dim)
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
        """Δx_c = x_d - x_a (m,) in the selected axes."""
        return self.x_d_rows - self.value(data)[self._row_index]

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
