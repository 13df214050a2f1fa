"""Landing attitude: the tilt of a sole and the swing sole's tilt offset loop."""

import math

import numpy as np
import pinocchio as pin
import pytest

from jacomp.walking.landing import MAX_TILT, LandingAttitude, tilt


def _sole(roll: float, pitch: float, yaw: float = 0.0) -> pin.SE3:
    return pin.SE3(pin.rpy.rpyToMatrix(roll, pitch, yaw), np.zeros(3))


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.5])
def test_tilt_is_roll_and_pitch_about_world_axes_whatever_the_heading(yaw):
    turn = pin.rpy.rpyToMatrix(0.0, 0.0, yaw)
    for axis, angle in ((0, 0.05), (1, -0.08)):
        vector = np.zeros(3)
        vector[axis] = angle
        rotation = pin.exp3(vector) @ turn  # tilted about a world axis after the heading
        expected = vector[:2]
        np.testing.assert_allclose(tilt(rotation), expected, atol=1e-12)
    np.testing.assert_allclose(tilt(turn), 0.0, atol=1e-15)


def _loop(attitude: LandingAttitude, disturbance: np.ndarray, samples: int, floor: np.ndarray) -> None:
    """A swinging right sole whose measured tilt is its floor's plus δ plus a disturbance."""
    for _ in range(samples):
        measured = floor + attitude.value + disturbance
        soles = (_sole(0.0, 0.0), _sole(*measured))
        attitude.update(soles, swing=1, loaded=np.array([True, False]))


def test_the_swing_sole_comes_back_to_the_floor_it_stood_on():
    T = 0.004
    attitude = LandingAttitude(gain=10.0, T=T)
    floor = np.array([0.01, -0.02])  # what the right sole read while it stood (encoder offsets)
    attitude.reset()
    attitude.update((_sole(0.0, 0.0), _sole(*floor)), swing=None, loaded=np.array([True, True]))
    disturbance = np.array([0.03, -0.04])  # the torso sways: the swing foot tilts with it
    _loop(attitude, disturbance, samples=int(0.5 / T), floor=floor)  # 5 time constants
    np.testing.assert_allclose(attitude.value, -disturbance, atol=0.01 * np.abs(disturbance).max())


def test_held_in_double_support_negated_at_a_switch_and_bounded():
    T = 0.004
    attitude = LandingAttitude(gain=10.0, T=T)
    attitude.reset()
    attitude.update((_sole(0.0, 0.0), _sole(0.0, 0.0)), swing=None, loaded=np.array([True, True]))
    _loop(attitude, np.array([0.5, -0.5]), samples=2000, floor=np.zeros(2))
    np.testing.assert_allclose(attitude.value, [-MAX_TILT, MAX_TILT])
    held = attitude.value.copy()
    rate = attitude.update((_sole(0.3, 0.3), _sole(0.3, 0.3)), swing=None, loaded=np.array([True, True]))
    np.testing.assert_array_equal(rate, 0.0)
    np.testing.assert_array_equal(attitude.value, held)
    attitude.switch()
    np.testing.assert_array_equal(attitude.value, -held)


def test_no_offset_with_a_zero_gain_or_a_flat_swing():
    T = 0.004
    off = LandingAttitude(gain=0.0, T=T)
    off.reset()
    _loop(off, np.array([0.1, 0.1]), samples=50, floor=np.zeros(2))
    np.testing.assert_array_equal(off.value, 0.0)
    on = LandingAttitude(gain=10.0, T=T)
    on.reset()
    _loop(on, np.zeros(2), samples=50, floor=np.array([0.02, 0.01]))
    assert math.isclose(float(np.abs(on.value).max()), 0.0, abs_tol=1e-12)
