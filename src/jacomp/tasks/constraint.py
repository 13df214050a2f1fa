"""Constraints J_c q̇ = c: a task coordinate whose velocity is prescribed (Sec. II)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector
from ..state import Kinematics
from .task import Task, Writer, copier

__all__ = ["Constraint"]


class Constraint:
    """J_c q̇_c = c on the coordinate of ``task`` (its target and gains are not used).

    ``c = 0`` (the default) holds the point where it is; a non-zero ``c`` (m,) moves it with
    that velocity, m/s and rad/s in the world frame. Scalars broadcast to all rows.
    """

    def __init__(self, task: Task, *, c: ArrayLike = 0.0) -> None:
        self.task = task
        self._c = self._as_velocity(c)  # written in place: the stack's writer is bound to it

    @property
    def c(self) -> NDArray[np.float64]:
        """The prescribed velocity c (m,), m/s and rad/s in the world frame (read-only)."""
        view = self._c.view()
        view.flags.writeable = False
        return view

    @property
    def kinematics(self) -> Kinematics:
        """What the constrained task reads from the state's data."""
        return self.task.kinematics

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
        self._c[...] = self._as_velocity(c)

    def writers(
        self, data: pin.Data, *, jacobian: NDArray[np.float64], rhs: NDArray[np.float64]
    ) -> tuple[Writer, ...]:
        """Bind the constraint's rows of the stack once: the writers fill J_c (m, nv) into
        ``jacobian`` and c (m,) into ``rhs`` at each sample."""
        return (self.task.jacobian_writer(data, jacobian), copier(self._c, rhs))

    def jacobian(self, data: pin.Data) -> NDArray[np.float64]:
        """J_c (m, nv) of the held task, in Pinocchio's v (the constraint J_c q̇ = c)."""
        return self.task.jacobian(data)

    def __repr__(self) -> str:
        return f"Constraint({self.task!r}, c={self.c.tolist()})"
