"""What a walking robot measures: joint encoders, a pelvis IMU and a force/torque sensor per ankle.

`Sensors` reads the plant's MuJoCo sensors once per control sample and applies a `SensorModel`
(white noise on every signal and a delay of whole samples), so that a controller sees what a
real robot would, never the simulator's state.
"""

from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import non_negative, positive
from ..errors import InvalidParameter
from ..models.robot import rotation_xyzw
from .plant import IMU_SITE, MujocoPlant

__all__ = ["Measurement", "SensorModel", "Sensors"]


class Measurement(NamedTuple):
    """One sample of the robot's sensors (arrays are copies)."""

    time: float
    """Plant time at which the signals were taken, s (before any delay)."""
    q_joints: NDArray[np.float64]
    """Encoder positions (n,), rad, in ``robot.joint_names`` order."""
    v_joints: NDArray[np.float64]
    """Encoder velocities (n,), rad/s."""
    imu_orientation: NDArray[np.float64]
    """Orientation of the IMU (base) frame in the world, unit quaternion (x, y, z, w)."""
    imu_angular_velocity: NDArray[np.float64]
    """Angular velocity (3,) of the base, rad/s, in the IMU frame (gyroscope)."""
    imu_acceleration: NDArray[np.float64]
    """Specific force (3,), m/s², in the IMU frame (accelerometer; +g upward at rest)."""
    wrenches: NDArray[np.float64]
    """Ground-reaction wrench at each sole (2, 6), rows left, right: force (N) and torque (N m)
    about the sole centre, in the sole frame (f_z > 0 when the foot bears weight). Measured by
    the ankle F/T sensor, so it includes the small weight of the foot below the sensor."""


@dataclass(frozen=True)
class SensorModel:
    """Noise (standard deviations of white Gaussian noise) and delay of the measured signals."""

    encoder_noise: float = 0.0
    """On joint positions, rad."""
    encoder_velocity_noise: float = 0.0
    """On joint velocities, rad/s."""
    gyro_noise: float = 0.0
    """rad/s."""
    accelerometer_noise: float = 0.0
    """m/s²."""
    orientation_noise: float = 0.0
    """rad, a random rotation of the IMU's attitude estimate."""
    force_noise: float = 0.0
    """N, on each force axis."""
    torque_noise: float = 0.0
    """N m, on each torque axis."""
    delay: float = 0.0
    """Latency of every signal, s; rounded to whole control samples."""

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            object.__setattr__(
                self, field.name, non_negative(getattr(self, field.name), f"sensor {field.name}")
            )


class Sensors:
    """Reads `Measurement`s from a floating-base `MujocoPlant` once per control sample of ``T`` s.

    ``seed`` seeds the noise, so that a trial is reproducible.
    """

    def __init__(
        self, plant: MujocoPlant, *, T: float, model: SensorModel | None = None, seed: int = 0
    ) -> None:
        if not plant.robot.floating_base:
            raise InvalidParameter(f"{plant.robot.name} has a fixed base: it has no IMU or sole sensors")
        self.plant, self.T = plant, positive(T, "T (sample period, s)")
        self._seed = seed
        self.model = SensorModel() if model is None else model
        delay = self.model.delay / T
        if abs(delay - round(delay)) > 1e-6:
            raise InvalidParameter(
                f"sensor delay {self.model.delay} s must be a multiple of the sample period T = {T} s"
            )
        self._buffer: deque[Measurement] = deque(maxlen=round(delay) + 1)
        self._rng = np.random.default_rng(seed)
        self._imu = [plant.sensor(f"{IMU_SITE}_{s}") for s in ("quat", "gyro", "accelerometer")]
        roles = ("left_sole", "right_sole")
        self._ft = [(plant.sensor(f"{r}_force"), plant.sensor(f"{r}_torque")) for r in roles]
        self._noisy = any(
            getattr(self.model, field.name) > 0
            for field in dataclasses.fields(self.model)
            if field.name != "delay"
        )

    def reset(self) -> None:
        """A new run: forget the delayed samples and restart the noise from the seed."""
        self._buffer.clear()
        self._rng = np.random.default_rng(self._seed)

    def read(self) -> Measurement:
        """The measurement seen now: taken ``delay`` ago (the oldest one at the start of a run)."""
        self._buffer.append(self._sample())
        return self._buffer[0]

    def _sample(self) -> Measurement:
        q, v = self.plant.joint_state()
        w, x, y, z = self._imu[0]
        wrenches = np.empty((2, 6))
        for i, (force, torque) in enumerate(self._ft):
            # MuJoCo's sensors give the wrench of the foot on the leg; the ground's on the foot is
            # its opposite (up to the foot's own weight)
            wrenches[i, :3], wrenches[i, 3:] = -force, -torque
        measurement = Measurement(
            self.plant.time,
            q.copy(),
            v.copy(),
            np.array([x, y, z, w]),
            self._imu[1].copy(),
            self._imu[2].copy(),
            wrenches,
        )
        return self._add_noise(measurement) if self._noisy else measurement

    def _add_noise(self, m: Measurement) -> Measurement:
        model, rng = self.model, self._rng
        n = len(m.q_joints)
        quaternion = m.imu_orientation
        if model.orientation_noise:
            rotation = rotation_xyzw(quaternion) @ pin.exp3(model.orientation_noise * rng.standard_normal(3))
            quaternion = pin.Quaternion(rotation).coeffs().copy()  # (x, y, z, w)
        noise = np.concatenate([np.full(3, model.force_noise), np.full(3, model.torque_noise)])
        return m._replace(
            q_joints=m.q_joints + model.encoder_noise * rng.standard_normal(n),
            v_joints=m.v_joints + model.encoder_velocity_noise * rng.standard_normal(n),
            imu_orientation=quaternion,
            imu_angular_velocity=m.imu_angular_velocity + model.gyro_noise * rng.standard_normal(3),
            imu_acceleration=m.imu_acceleration + model.accelerometer_noise * rng.standard_normal(3),
            wrenches=m.wrenches + noise * rng.standard_normal((2, 6)),
        )
