"""Constraints J_c q̇ = c: a task coordinate whose velocity is prescribed (Sec. II)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector
from .task import Task

__all__ = ["Constraint"]


class Constraint:
    """J_c q̇_c = c on the coordinate of ``task`` (its target and gains are not used).

    ``c = 0`` (the default) holds the point where it is; a non-zero ``c`` (m,) moves it with
    that velocity, m/s and rad/s in the world frame. Scalars broadcast to all rows.
    """

    def __init__(self, task: Task, *, c: ArrayLike = 0.0) -> None:
        self.task = task
        self.c = self._as_velocity(c)

    @property
    def dim(self) -> int:
        """Number of rows m_c of the constraint (those of its task)."""
        return self.task.dim

    @property
    def labels(self) -> tuple[str, ...]:
        """Names of the constraint's rows, e.g. ``("foot_x", "foot_y")``."""
        return self.task.labels

    def _as_velocity(self, c: ArrayLike) -> NDArray[np.float64]:
        c = np.asarray(c, dtype=float)
        if c.ndim == 0:
            c = np.full(self.dim, float(c))
        return as_vector(c, self.dim, f"{self.task.name}: constraint velocity c")

    def set_velocity(self, c: ArrayLike) -> None:
        """Prescribe the velocity c (m,) of the constrained coordinate."""
        self.c = self._as_velocity(c)

    def jacobian(self, data: pin.Data) -> NDArray[np.float64]:
        """J_c (m, nv)."""
        return self.task.jacobian(data)

    def __repr__(self) -> str:
        return f"Constraint({self.task!r}, c={self.c.tolist()})"
