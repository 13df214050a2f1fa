"""Body attitude: the base tilt task's error and its loop through the IMU."""

import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc
from jacomp.sim.sensors import Measurement
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import generate_gait
from jacomp.walking import FeedbackGains, WalkingCompensator
from jacomp.walking.attitude import BodyAttitude, planned_tilts
from jacomp.walking.landing import tilt


@pytest.fixture(scope="module")
def biped():
    robot = jc.load_robot("biped17")
    return robot, generate_gait(robot, GaitParameters(steps=2, length=0.06)).trajectory


def _with_base_rotation(q: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    q = q.copy()
    x, y, z, w = pin.Quaternion(rotation).coeffs()
    q[3:7] = [x, y, z, w]
    return q


def test_the_task_error_is_the_planned_minus_the_measured_tilt(biped):
    robot, _trajectory = biped
    plan_tilt, imu_tilt = np.array([0.02, -0.03]), np.array([-0.04, 0.05])
    heading = pin.exp3(np.array([0.0, 0.0, 0.6]))
    planned = _with_base_rotation(robot.q0, pin.exp3(np.r_[plan_tilt, 0.0]) @ heading)
    measured = _with_base_rotation(robot.q0, pin.exp3(np.r_[imu_tilt, 0.0]) @ heading.T)
    attitude = BodyAttitude(robot, planned_tilts(planned[None, :]), FeedbackGains(attitude_gain=2.0))
    attitude.set_target(0, measured)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, measured)
    np.testing.assert_allclose(attitude.task.error(data), plan_tilt - imu_tilt, atol=1e-12)
    assert attitude.task.labels == ("pelvis_rx", "pelvis_ry")


def _standing_loop(robot, trajectory, gains: FeedbackGains, offset: np.ndarray, seconds: float) -> float:
    """A robot standing on its planned left sole whose joints sit ``offset`` below the encoders
    (perfect servos: the encoders read q_d); the IMU reads the true base. Returns the largest
    true base tilt error from the plan over the last sample, rad."""
    walker = WalkingCompensator(robot, trajectory, feedback="zmp", gains=gains)
    walker.reset()
    model, data = robot.model, robot.model.createData()
    q_t, v_t = trajectory.q[0], np.zeros(robot.n_joints)
    planned = trajectory.configurations(robot)[0]
    pin.framesForwardKinematics(model, data, planned)
    left = robot.frame_id(robot.frame("left_sole"))
    sole_plan = data.oMf[left].copy()
    weight = sum(i.mass for i in model.inertias) * -model.gravity.linear[2]
    wrenches = np.zeros((2, 6))
    wrenches[:, 2] = weight / 2
    q_d = q_t.copy()
    for k in range(int(seconds / walker.T)):
        q = robot.q0.copy()
        q[robot.idx_q] = q_d - offset
        pin.framesForwardKinematics(model, data, q)
        base = sole_plan * data.oMf[left].inverse()  # the stance sole stays flat where planned
        q = _with_base_rotation(q, base.rotation)
        measurement = Measurement(
            k * walker.T, q_d.copy(), np.zeros(robot.n_joints), q[3:7].copy(), np.zeros(3),
            np.array([0.0, 0.0, 9.81]), wrenches,
        )  # fmt: skip
        q_d = walker.step(0, q_t=q_t, v_t=v_t, measurement=measurement).q_d
    return float(np.abs(tilt(base.rotation) - tilt(pin.Quaternion(planned[6], *planned[3:6]).matrix())).max())


def test_the_loop_through_the_imu_removes_a_stance_leg_encoder_offset(biped):
    robot, trajectory = biped
    offset = np.zeros(robot.n_joints)
    offset[robot.joint_names.index("left_ankle_pitch")] = 0.02  # rad: tilts the whole robot
    still = FeedbackGains(learning_rate=0.0, lateral_learning_rate=0.0, posture_gain=0.0)
    untouched = _standing_loop(robot, trajectory, still, offset, seconds=1.0)
    assert untouched == pytest.approx(0.02, rel=0.05)  # the kinematics alone cannot see it
    corrected = dict(still.__dict__, attitude_gain=5.0)
    remaining = _standing_loop(robot, trajectory, FeedbackGains(**corrected), offset, seconds=1.0)
    assert remaining < 0.01 * 0.02  # e^-5 after 1 s at K_A = 5 s⁻¹


def test_damping_needs_the_attitude_task():
    with pytest.raises(jc.InvalidParameter, match="attitude_gain > 0"):
        FeedbackGains(attitude_damping=0.3)
