"""Frame task: the position (and optionally orientation) of a frame in selected axes."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import parse_axes
from ..errors import InvalidAxes
from ..models.robot import Robot
from ..state import Kinematics
from .task import DEFAULT_GAIN_D, DEFAULT_GAIN_P, Task, Writer, row_index

__all__ = ["FrameTask"]

_AXIS_NAMES = "xyz"


class FrameTask(Task):
    """Position of ``frame`` in ``axes`` and rotation about ``angular_axes``, world frame.

    Rows are ordered: selected position axes, then selected angular axes. The position error
    is x_d - x_a in metres; the orientation error is log3(R_d R_a^T) in radians (world frame),
    matching the angular rows of the ``LOCAL_WORLD_ALIGNED`` frame Jacobian.
    """

    full_dim = 6

    def __init__(
        self,
        robot: Robot,
        frame: str,
        *,
        axes: str = "xyz",
        angular_axes: str = "",
        gain_p: ArrayLike = DEFAULT_GAIN_P,
        gain_d: ArrayLike = DEFAULT_GAIN_D,
    ) -> None:
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        linear = parse_axes(axes, f"{frame}: axes", allow_empty=True)
        angular = parse_axes(angular_axes, f"{frame}: angular_axes", allow_empty=True)
        if not linear and not angular:
            raise InvalidAxes(f"{frame}: select at least one of axes or angular_axes")
        rows = linear + tuple(3 + i for i in angular)
        labels = tuple(f"{frame}_{_AXIS_NAMES[i]}" for i in linear) + tuple(
            f"{frame}_r{_AXIS_NAMES[i]}" for i in angular
        )
        self._linear = row_index(linear)
        self._angular = row_index(angular)
        self._has_orientation = bool(angular)
        self._R_d = np.eye(3)
        super().__init__(robot, rows=rows, name=frame, labels=labels, gain_p=gain_p, gain_d=gain_d)

    @property
    def kinematics(self) -> Kinematics:
        """The placement of the task's frame only."""
        return Kinematics(frames=(self.frame_id,))

    @property
    def has_orientation(self) -> bool:
        """True when the task has angular rows (its target is then a ``pin.SE3``)."""
        return self._has_orientation

    @property
    def target_rotation(self) -> NDArray[np.float64]:
        """R_d (3, 3), the target rotation (identity until set or captured), a copy."""
        return self._R_d.copy()

    def value(self, data: pin.Data) -> NDArray[np.float64]:
        """[position (3,), rotation vector log3(R) (3,)] of the frame in the world."""
        placement = data.oMf[self.frame_id]
        return np.concatenate([placement.translation, pin.log3(placement.rotation)])

    def capture_target(self, data: pin.Data) -> None:
        """Hold the frame's current placement: its position and, for angular rows, its rotation."""
        super().capture_target(data)
        self._R_d[...] = data.oMf[self.frame_id].rotation  # in place: the core's feed reads it

    def set_target(self, x_d: ArrayLike | pin.SE3, xdot_d: ArrayLike | None = None) -> None:
        """x_d: the selected position coordinates (m,), or a full target pose as ``pin.SE3``."""
        if isinstance(x_d, pin.SE3):
            full = np.concatenate([x_d.translation, pin.log3(x_d.rotation)])
            super().set_target(full[self.rows], xdot_d)
            self._R_d[...] = x_d.rotation
            return
        if self.has_orientation:
            raise InvalidAxes(f"{self.frame}: a task with angular rows takes its target as a pin.SE3")
        super().set_target(x_d, xdot_d)

    def jacobian(self, data: pin.Data) -> NDArray[np.float64]:
        """The frame Jacobian (m, nv), world-aligned (linear rows m/s, angular rad/s per unit of v)."""
        jac = pin.getFrameJacobian(self.robot.model, data, self.frame_id, pin.LOCAL_WORLD_ALIGNED)
        return jac[self.rows]

    def error(self, data: pin.Data) -> NDArray[np.float64]:
        """Δx_c (m,): x_d - x_a on the position rows (m), log3(R_d R_aᵀ) on the angular rows (rad)."""
        placement = data.oMf[self.frame_id]
        err_linear = self._x_d[self._linear] - placement.translation[self._linear]
        if not self._has_orientation:
            return err_linear
        err_angular = pin.log3(self._R_d @ placement.rotation.T)[self._angular]
        return np.concatenate([err_linear, err_angular])

    def jacobian_writer(self, data: pin.Data, out: NDArray[np.float64]) -> Writer:
        """A function writing the selected rows of the world-aligned frame Jacobian into ``out`` (m, nv)."""
        get, model, frame_id, rows = pin.getFrameJacobian, self.robot.model, self.frame_id, self._row_index
        world_aligned = pin.LOCAL_WORLD_ALIGNED

        def write() -> None:
            out[...] = get(model, data, frame_id, world_aligned)[rows]

        return write

    def error_writer(self, data: pin.Data, out: NDArray[np.float64]) -> Writer:
        """A function writing `error` into ``out`` (m,): in place for position rows only."""
        if self._has_orientation:
            return super().error_writer(data, out)
        translation, axes = data.oMf[self.frame_id].translation, self._linear  # view, updated in place
        x_d = self._x_d_rows  # updated in place by set_target and capture_target

        def write() -> None:  # position rows only: x_d_rows are the selected position axes
            np.subtract(x_d, translation[axes], out=out)

        return write
