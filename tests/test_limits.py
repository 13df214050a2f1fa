"""Joint limits in the online path: no command leaves the URDF's limits."""

import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc


@pytest.fixture(scope="module")
def biped():
    return jc.load_robot("biped17")


def _drive(robot, compensator, steps):
    """Perfect joint tracking: the measured state is the last command, the base placed so that
    the support sole stays where it was."""
    support = robot.frame_id(compensator.support)
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, robot.q0)
    held = data.oMf[support].copy()
    q_t = robot.joints(robot.q0)
    q_a = robot.q0.copy()
    for _ in range(steps):
        correction = compensator.step(q_t=q_t, v_t=np.zeros(robot.n_joints), q_a=q_a, v_a=np.zeros(robot.nv))
        moved = robot.configuration(correction.q_d, base=pin.SE3ToXYZQUAT(pin.SE3.Identity()))
        pin.framesForwardKinematics(model, data, moved)
        q_a = robot.configuration(correction.q_d, base=pin.SE3ToXYZQUAT(held * data.oMf[support].inverse()))
        yield correction, q_a


@pytest.mark.slow
def test_commands_stay_within_position_and_velocity_limits(biped):
    com = jc.ComTask(biped, axes="xy", gain_p=20.0, gain_d=0.0)
    com.set_target(biped.com(biped.q0)[:2] + np.array([0.5, 0.0]))  # far out of reach
    compensator = jc.Compensator(biped, [com], support="left_sole")
    limits = compensator.limits
    scales = []
    for correction, _ in _drive(biped, compensator, 400):
        assert (correction.q_d >= limits.lower - 1e-12).all() and (
            correction.q_d <= limits.upper + 1e-12
        ).all()
        assert (np.abs(correction.v_d) <= limits.velocity + 1e-12).all()
        scales.append(correction.scale)
    assert min(scales) < 1.0  # the limits did act
    at_stop = (np.isclose(correction.q_d, limits.lower) | np.isclose(correction.q_d, limits.upper)).sum()
    assert at_stop >= 1


@pytest.mark.slow
def test_a_joint_at_its_stop_does_not_freeze_the_others(talos):
    """Talos's grippers sit on their upper limit in half_sitting; the CoM still moves."""
    com = jc.ComTask(talos, axes="xy", gain_p=5.0, gain_d=0.0)
    start = talos.com(talos.q0)
    com.set_target(start[:2] + np.array([0.0, 0.02]))
    compensator = jc.Compensator(talos, [com], support="left_sole_link")
    *_, (correction, q_a) = _drive(talos, compensator, 250)
    moved = talos.com(q_a)[:2] - start[:2]
    assert moved[1] > 0.01
    grippers = [talos.joint_names.index(j) for j in ("gripper_left_joint", "gripper_right_joint")]
    assert (correction.q_d[grippers] <= 0.0).all()


def test_raise_policy_refuses_and_leaves_the_state(biped):
    com = jc.ComTask(biped, axes="xy", gain_p=20.0, gain_d=0.0)
    com.set_target(biped.com(biped.q0)[:2] + np.array([0.5, 0.0]))
    compensator = jc.Compensator(
        biped, [com], support="left_sole", limits=jc.JointLimits(biped, policy="raise")
    )
    last = compensator.dq
    with pytest.raises(jc.JointLimitExceeded, match="beyond its limit") as caught:
        for _ in _drive(biped, compensator, 400):
            last = compensator.dq
    assert caught.value.joint in biped.joint_names
    np.testing.assert_array_equal(compensator.dq, last)


def test_reference_beyond_a_limit_and_absurd_inputs_are_refused(biped):
    compensator = jc.Compensator(biped, [jc.ComTask(biped, axes="xy")], support="left_sole")
    q_t = biped.joints(biped.q0)
    zeros = np.zeros(biped.n_joints)
    for value in (1e308, 10.0):
        bad = q_t.copy()
        bad[biped.joint_names.index("left_knee")] = value
        with pytest.raises(jc.JointLimitExceeded, match="left_knee"):
            compensator.step(q_t=bad, v_t=zeros, q_a=biped.q0, v_a=np.zeros(biped.nv))
    with pytest.raises(jc.NonFiniteValue, match="complex"):
        compensator.step(q_t=q_t.astype(complex), v_t=zeros, q_a=biped.q0, v_a=np.zeros(biped.nv))
    np.testing.assert_array_equal(compensator.dq, zeros)
    with pytest.raises(jc.InvalidParameter, match="scale, raise"):
        jc.JointLimits(biped, policy="clip")


def test_apply_and_check_reference_validate_their_inputs(scara):
    limits = jc.JointLimits(scara)
    z4 = np.zeros(4)
    with pytest.raises(jc.NonFiniteValue, match="v_c"):
        limits.apply(q_t=scara.q0, v_t=z4, dq=z4, v_c=np.array([np.nan, 0, 0, 0]), T=0.004)
    for size in (1, 3):
        with pytest.raises(jc.ShapeMismatch, match="v_c"):
            limits.apply(q_t=scara.q0, v_t=z4, dq=z4, v_c=np.ones(size), T=0.004)
    with pytest.raises(jc.NonFiniteValue, match="q_t"):
        limits.check_reference(np.full(4, np.nan))


def test_limits_with_lower_above_upper_are_refused(scara):
    model = scara.model.copy()
    model.lowerPositionLimit[1], model.upperPositionLimit[1] = 1.0, -1.0
    robot = jc.Robot(name="inverted", model=model, urdf_xml=scara.urdf_xml, floating_base=False, q0=scara.q0)
    with pytest.raises(jc.InvalidParameter, match="lower > upper"):
        jc.JointLimits(robot)
