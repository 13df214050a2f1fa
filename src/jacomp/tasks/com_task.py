"""Centre-of-mass task: the CoM of the whole robot in selected axes."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import parse_axes
from ..models.robot import Robot
from ..state import Kinematics
from .task import DEFAULT_GAIN_D, DEFAULT_GAIN_P, Task, Writer

__all__ = ["ComTask"]


class ComTask(Task):
    """Position of the centre of mass in ``axes``, world frame, metres (the paper's CoM task)."""

    def __init__(
        self,
        robot: Robot,
        *,
        axes: str = "xy",
        gain_p: ArrayLike = DEFAULT_GAIN_P,
        gain_d: ArrayLike = DEFAULT_GAIN_D,
    ) -> None:
        rows = parse_axes(axes, "com: axes")
        labels = tuple(f"com_{'xyz'[i]}" for i in rows)
        super().__init__(robot, rows=rows, name="com", labels=labels, gain_p=gain_p, gain_d=gain_d)

    @property
    def kinematics(self) -> Kinematics:
        """The CoM and its Jacobian, no frame."""
        return Kinematics(frames=(), com=True)

    def value(self, data: pin.Data) -> NDArray[np.float64]:
        """The whole-body CoM (3,) in the world frame, m."""
        return data.com[0]

    def jacobian(self, data: pin.Data) -> NDArray[np.float64]:
        """J_com (m, nv) of the selected axes, world frame, in Pinocchio's v (m/s per unit of v)."""
        return data.Jcom[self.rows]

    def jacobian_writer(self, data: pin.Data, out: NDArray[np.float64]) -> Writer:
        """A function copying the selected rows of ``data.Jcom`` into ``out`` (m, nv)."""
        jacobian, rows = data.Jcom, self._row_index  # (3, nv) view, updated in place

        def write() -> None:
            out[...] = jacobian[rows]

        return write

    def error_writer(self, data: pin.Data, out: NDArray[np.float64]) -> Writer:
        """A function writing Δx_c = x_d - CoM (m,), m, in the selected axes into ``out``."""
        com, rows, x_d = data.com[0], self._row_index, self._x_d_rows  # views, updated in place

        def write() -> None:
            np.subtract(x_d, com[rows], out=out)

        return write
