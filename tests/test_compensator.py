import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc


def _foot_compensator(scara, **kwargs):
    foot = jc.FrameTask(scara, "foot", axes="xy", gain_p=5.0, gain_d=0.0)
    foot.set_target([2.2, 0.0])
    return jc.Compensator(scara, [foot], **kwargs)


def test_step_superimposes_the_integrated_correction(scara, rng):
    comp = _foot_compensator(scara, T=0.004, inverse=jc.PseudoInverse())
    q_t, v_t = scara.q0, rng.standard_normal(4)
    q_a = scara.q0 + 0.01 * rng.standard_normal(4)
    v_a = np.zeros(4)
    first = comp.step(q_t=q_t, v_t=v_t, q_a=q_a, v_a=v_a)
    J = comp.stack.J.copy()
    x_a = scara.frame_placement(q_a, "foot").translation[:2]
    v_c = np.linalg.pinv(J) @ (5.0 * (np.array([2.2, 0.0]) - x_a))
    np.testing.assert_allclose(first.v_c, v_c, atol=1e-12)
    np.testing.assert_allclose(first.q_d, q_t + 0.004 * v_c, atol=1e-12)
    np.testing.assert_allclose(first.v_d, v_t + v_c, atol=1e-12)
    np.testing.assert_allclose(first.x_err, np.array([2.2, 0.0]) - x_a, atol=1e-12)
    assert first.v_c_norm == pytest.approx(np.linalg.norm(v_c))
    second = comp.step(q_t=q_t, v_t=v_t, q_a=q_a, v_a=v_a)
    np.testing.assert_allclose(second.dq, 0.004 * 2 * v_c, atol=1e-12)
    comp.reset()
    np.testing.assert_array_equal(comp.dq, np.zeros(4))


def test_condition_diagnostic_matches_the_gram_matrix(scara):
    k = 1e-4
    comp = _foot_compensator(scara, inverse=jc.SRInverse(k))
    correction = comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4))
    J = comp.stack.J
    exact = np.linalg.cond(J @ J.T + k * np.eye(2))
    assert exact / 2 <= correction.condition <= exact * 2  # 1-norm estimate within a factor m
    sigma = comp.singular_values()
    np.testing.assert_allclose(sigma, np.linalg.svd(J, compute_uv=False))
    assert sigma[0] >= sigma[1] > 0


def test_task_without_target_holds_its_first_value(scara):
    comp = jc.Compensator(scara, [jc.FrameTask(scara, "hip", axes="xy")])
    q_a = scara.q0 + 0.05
    first = comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=q_a, v_a=np.zeros(4))
    np.testing.assert_allclose(first.x_err, 0.0, atol=1e-14)
    second = comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4))
    held = scara.frame_placement(q_a, "hip").translation[:2]
    np.testing.assert_allclose(second.x_err, held - scara.frame_placement(scara.q0, "hip").translation[:2])
    comp.reset()  # captures again
    np.testing.assert_allclose(
        comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4)).x_err, 0.0, atol=1e-14
    )


@pytest.mark.parametrize("which", ["q_t", "v_t", "q_a", "v_a"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_raises_and_leaves_the_state_unchanged(scara, which, bad):
    comp = _foot_compensator(scara)
    comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4))
    before = comp.dq
    inputs = {"q_t": scara.q0.copy(), "v_t": np.zeros(4), "q_a": scara.q0.copy(), "v_a": np.zeros(4)}
    inputs[which][2] = bad
    with pytest.raises(jc.NonFiniteValue, match=which):
        comp.step(**inputs)
    np.testing.assert_array_equal(comp.dq, before)


@pytest.mark.parametrize("which", ["q_t", "v_t", "q_a", "v_a"])
def test_wrong_sizes_raise_expected_got(scara, which):
    comp = _foot_compensator(scara)
    inputs = {"q_t": scara.q0, "v_t": np.zeros(4), "q_a": scara.q0, "v_a": np.zeros(4)}
    inputs[which] = np.zeros(5)
    with pytest.raises(jc.ShapeMismatch, match=f"{which}: expected 4"):
        comp.step(**inputs)
    np.testing.assert_array_equal(comp.dq, np.zeros(4))


def test_singular_stack_raises_and_leaves_the_state_unchanged(scara):
    comp = _foot_compensator(scara, inverse=jc.PseudoInverse())
    comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4))
    before = comp.dq
    stretched = np.zeros(4)  # all links in a line: the foot Jacobian loses rank in x
    with pytest.raises(jc.SingularJacobian):
        comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=stretched, v_a=np.zeros(4))
    np.testing.assert_array_equal(comp.dq, before)


def test_invalid_period_and_reset(scara):
    with pytest.raises(jc.InvalidParameter, match="T"):
        _foot_compensator(scara, T=0.0)
    with pytest.raises(jc.InvalidParameter, match="T"):
        _foot_compensator(scara, T=-0.004)
    comp = _foot_compensator(scara)
    with pytest.raises(jc.ShapeMismatch):
        comp.reset(np.zeros(3))


@pytest.mark.slow
def test_sr_inverse_keeps_the_correction_bounded_for_an_unreachable_target(scara):
    """Target 4 m beyond reach: the chain stretches into the singularity (kinematic loop)."""
    k, gain = 1e-2, 1.0
    peaks = {}
    for inverse in (jc.SRInverse(k), jc.PseudoInverse()):
        foot = jc.FrameTask(scara, "foot", axes="xy", gain_p=gain, gain_d=0.0)
        foot.set_target([8.0, 0.0])
        # the raw method of Sec. V: no joint limits between the inverse and what is measured
        comp = jc.Compensator(scara, [foot], inverse=inverse, limits=jc.JointLimits.unbounded(scara))
        q = scara.q0.copy()
        norms = []
        try:
            for _ in range(3000):
                correction = comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=q, v_a=np.zeros(4))
                q = correction.q_d
                norms.append(correction.v_c_norm)
                if isinstance(inverse, jc.SRInverse):
                    # ‖J^*‖ = max σ / (σ² + k) <= 1 / (2 √k), whatever the configuration
                    assert correction.v_c_norm <= gain * np.linalg.norm(correction.x_err) / (2 * np.sqrt(k))
        except jc.SingularJacobian:
            norms.append(np.inf)
        peaks[type(inverse).__name__] = max(norms)
        if isinstance(inverse, jc.SRInverse):
            assert norms[-1] < 1e-6  # at rest, stretched toward the target
            reach = np.linalg.norm(scara.frame_placement(q, "foot").translation)
            assert reach == pytest.approx(4.0, abs=1e-6)
    assert peaks["SRInverse"] < 25.0
    assert peaks["PseudoInverse"] > 10 * peaks["SRInverse"]  # the pseudoinverse blows up or raises


def test_floating_base_corrects_only_the_joints(talos):
    """Talos, left sole as support, right sole held: the CoM moves 3 cm toward the left foot."""
    com = jc.ComTask(talos, axes="xy", gain_p=5.0, gain_d=0.0)
    right = jc.Constraint(jc.FrameTask(talos, "right_sole_link", axes="xyz", angular_axes="xyz"))
    comp = jc.Compensator(talos, [com], [right], support="left_sole_link", inverse=jc.PseudoInverse())
    start = talos.com(talos.q0)
    com.set_target(start[:2] + np.array([0.0, 0.03]))
    model, data = talos.model, talos.model.createData()
    left = talos.frame_id("left_sole_link")
    pin.framesForwardKinematics(model, data, talos.q0)
    world_left, world_right = data.oMf[left].copy(), data.oMf[talos.frame_id("right_sole_link")].copy()
    q_t = talos.joints(talos.q0)
    q_a = talos.q0.copy()
    for _ in range(600):  # 2.4 s of samples, perfect joint tracking, base from the held support
        correction = comp.step(q_t=q_t, v_t=np.zeros(32), q_a=q_a, v_a=np.zeros(38))
        assert correction.q_d.shape == (32,)
        np.testing.assert_allclose(comp.stack.J @ correction.v_c, comp.stack.rhs, atol=1e-9)
        moved = talos.configuration(correction.q_d, base=pin.SE3ToXYZQUAT(pin.SE3.Identity()))
        pin.framesForwardKinematics(model, data, moved)
        base = world_left * data.oMf[left].inverse()
        q_a = talos.configuration(correction.q_d, base=pin.SE3ToXYZQUAT(base))
    np.testing.assert_allclose(talos.com(q_a)[:2], start[:2] + np.array([0.0, 0.03]), atol=1e-4)
    final_right = talos.frame_placement(q_a, "right_sole_link")
    assert np.linalg.norm(final_right.translation - world_right.translation) < 1e-3
    assert np.linalg.norm(pin.log3(final_right.rotation @ world_right.rotation.T)) < 1e-3


def test_a_failed_first_step_captures_no_target(scara):
    hip = jc.FrameTask(scara, "hip", axes="xy")  # no target: it would hold the first measured value
    comp = jc.Compensator(scara, [hip, jc.FrameTask(scara, "foot", axes="xy")], inverse=jc.PseudoInverse())
    with pytest.raises(jc.SingularJacobian):
        comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=np.zeros(4), v_a=np.zeros(4))  # stretched: singular
    assert hip.target is None
    comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4))
    np.testing.assert_allclose(hip.target, [0.5, 1.0])


def test_limiter_gains_are_checked(scara):
    from jacomp.limiter import LyapunovLimiter

    with pytest.raises(jc.InvalidGain, match="K_D"):
        LyapunovLimiter(K_P=2000.0, K_D=-5.0)
    with pytest.raises(jc.ShapeMismatch, match="expected 4"):
        jc.Compensator(
            scara, [jc.FrameTask(scara, "foot", axes="xy")], limiter=LyapunovLimiter([1.0, 2.0, 3.0], 1.0)
        )


@pytest.mark.parametrize(
    ("option", "value"),
    [("T", "fast"), ("T", 1j), ("T", np.complex128(0.004 + 1j)), ("T", 1e300), ("posture_gain", 1e300)],
)
def test_periods_and_gains_are_real_numbers_within_bounds(scara, option, value):
    with pytest.raises(jc.InvalidParameter, match=option):
        _foot_compensator(scara, **{option: value})


@pytest.mark.parametrize("which", ["q_t", "v_t", "q_a", "v_a"])
def test_absurd_inputs_are_refused_before_they_reach_q_d(scara, which):
    comp = _foot_compensator(scara)
    comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4))
    before = comp.dq
    inputs = {"q_t": scara.q0.copy(), "v_t": np.zeros(4), "q_a": scara.q0.copy(), "v_a": np.zeros(4)}
    inputs[which][:] = 1e308
    refused = jc.JointLimitExceeded if which == "q_t" else jc.InvalidParameter  # q_t: names the joint
    with pytest.raises(refused, match="reference position" if which == "q_t" else which):
        comp.step(**inputs)
    np.testing.assert_array_equal(comp.dq, before)
    with pytest.raises(jc.InvalidParameter, match="dq"):
        comp.reset(np.full(4, 1e308))
    inputs[which] = ["a"] * 4
    with pytest.raises(jc.ShapeMismatch, match=which):
        comp.step(**inputs)


def test_a_base_quaternion_of_the_wrong_norm_is_refused(talos):
    com = jc.ComTask(talos, axes="xy", gain_p=5.0, gain_d=0.0)
    comp = jc.Compensator(talos, [com], support="left_sole_link")
    q_a = talos.q0.copy()
    q_a[3:7] = 0.0
    with pytest.raises(jc.InvalidParameter, match="quaternion"):
        comp.step(q_t=talos.joints(talos.q0), v_t=np.zeros(talos.n_joints), q_a=q_a, v_a=np.zeros(talos.nv))
    np.testing.assert_array_equal(comp.dq, np.zeros(talos.n_joints))


def test_limits_of_another_robot_are_refused(scara, talos):
    com = jc.ComTask(talos, axes="xy")
    with pytest.raises(jc.InvalidParameter, match=r"limits.*scara4"):
        jc.Compensator(talos, [com], support="left_sole_link", limits=jc.JointLimits(scara))
