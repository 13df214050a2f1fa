"""The Lyapunov bound of eq. (14), V and V̇ from logs (Sec. IV-B), and the limiter."""

import numpy as np
import pytest

import jacomp as jc
from jacomp.analysis.lyapunov import lyapunov_series
from jacomp.limiter import LyapunovLimiter, velocity_bound
from jacomp.sim import JointPD, MujocoPlant, simulate

K_P, K_D = 2000.0, 90.0


def test_bound_readings_by_hand():
    args = dict(q_e=np.array([0.01, -0.02]), v_a=np.array([0.3, 0.1]), v_t=np.array([0.05, 0.0]))
    paper = velocity_bound(**args, v_c=np.array([0.2, -0.4]), K_P=K_P, K_D=K_D, form="paper")
    np.testing.assert_allclose(
        paper.bound, [K_D * 0.09 / (K_P * 1e-4) - 0.05 + 0.6, K_D * 0.01 / (K_P * 4e-4) + 0.2]
    )
    np.testing.assert_array_equal(paper.sign, [-1.0, -1.0])  # q̇_e = q̇_ref + q̇_c - q̇_a
    derived = velocity_bound(**args, K_P=K_P, K_D=K_D, form="derived")
    np.testing.assert_allclose(
        derived.bound, [K_D * 0.09 / (K_P * 0.01) - 0.05 + 0.6, K_D * 0.01 / (K_P * -0.02) + 0.2]
    )
    np.testing.assert_array_equal(derived.sign, [1.0, -1.0])
    pd = velocity_bound(**args, K_P=K_P, K_D=K_D, form="pd")
    s = K_P * args["q_e"] + K_D * args["v_a"]
    np.testing.assert_allclose(pd.bound, K_D * args["v_a"] ** 2 / s - args["v_t"])
    np.testing.assert_array_equal(pd.violated([pd.bound[0] + 1.0, 0.0]), [True, False])
    at_rest = velocity_bound(q_e=[0.0], v_a=[0.0], v_t=[0.0], K_P=K_P, K_D=K_D, form="derived")
    assert at_rest.sign[0] == 0.0 and not at_rest.violated([5.0])[0]  # no bound where q_e = 0
    with pytest.raises(jc.InvalidParameter, match="v_c"):
        velocity_bound(**args, K_P=K_P, K_D=K_D, form="paper")
    with pytest.raises(jc.InvalidParameter, match="form"):
        velocity_bound(**args, K_P=K_P, K_D=K_D, form="other")


def _foot_out(robot, gain_p, limiter=None, duration=4.0):
    foot = jc.FrameTask(robot, "foot", axes="xy", gain_p=gain_p)
    foot.set_target(robot.frame_placement(robot.q0, "foot").translation[:2] + np.array([0.2, 0.0]))
    compensator = jc.Compensator(robot, [foot], limiter=limiter)
    log = simulate(
        MujocoPlant(robot), JointPD(robot, K_P=K_P, K_D=K_D), compensator, q_t=robot.q0, duration=duration
    )
    return log, np.linalg.norm(log.x_err, axis=1)  # the foot task's (x, y) rows


@pytest.mark.slow
def test_lyapunov_series_from_a_log(scara):
    log, _ = _foot_out(scara, 5.0, duration=2.0)
    pd = lyapunov_series(scara, log, K_P=K_P, K_D=K_D, form="pd")
    printed = lyapunov_series(scara, log, K_P=K_P, K_D=K_D, form="paper")
    scale = np.abs(pd.V_dot_measured).max()
    # V (eq. 8) rises while the correction injects energy, then decays to 0 at the target
    assert pd.V.max() > 10 * pd.V[0] and pd.V[-1] < 1e-6 * pd.V.max()
    # the PD law's V̇ is what the plant does; eq. (12) as printed is not (sign slip in eq. 11)
    assert np.abs(pd.V_dot - pd.V_dot_measured)[5:-5].max() < 0.1 * scale
    assert np.abs(printed.V_dot - printed.V_dot_measured)[5:-5].max() > 0.5 * scale
    assert pd.violated.shape == (len(log), 4) and 0.0 < pd.violation_fraction < 1.0
    first_t, first_joint = pd.violations()[0]
    assert first_joint in scara.joint_names and first_t >= 0.0


@pytest.mark.slow
def test_the_limiter_settles_a_too_high_gamma_p(scara):
    """Γ_P = 20 1/s is beyond the oscillation onset (18.7 1/s): the loop oscillates and grows."""
    _, free = _foot_out(scara, 20.0)
    log, limited = _foot_out(scara, 20.0, limiter=LyapunovLimiter(K_P, K_D))
    t = log.t
    assert free[t > 3.0].max() > 5e-3  # without the limiter: not settled, oscillating
    assert limited[t > 3.0].max() < 1e-3  # with it: within 1 mm after 3 s
    # the strict V̇ <= 0 reading bounds a far too high Γ_P that diverges without it
    _, diverging = _foot_out(scara, 40.0, duration=6.0)
    _, bounded = _foot_out(scara, 40.0, limiter=LyapunovLimiter(K_P, K_D, form="pd"), duration=6.0)
    assert diverging[-500:].max() > 0.3 and bounded[-500:].max() < 0.03


def test_limiter_scale_is_reported(scara):
    foot = jc.FrameTask(scara, "foot", axes="xy")
    foot.set_target([2.2, 0.0])
    comp = jc.Compensator(scara, [foot], limiter=LyapunovLimiter(K_P, K_D))
    first = comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4))
    assert first.scale == 1.0  # no PD error yet: no bound
    # joints creeping against the correction: the bound leaves no room, the sample adds nothing
    against = comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=-0.01 * np.sign(first.v_c))
    assert against.scale == 0.0
    np.testing.assert_array_equal(against.dq, first.dq)
    # creeping along it: the correction is slowed down, not stopped
    along = comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=0.01 * np.sign(first.v_c))
    assert 0.0 < along.scale < 1.0
    assert (
        jc.Compensator(scara, [foot]).step(q_t=scara.q0, v_t=np.zeros(4), q_a=scara.q0, v_a=np.zeros(4)).scale
        == 1.0
    )
    with pytest.raises(jc.InvalidParameter, match="limiter"):
        LyapunovLimiter(K_P, K_D, form="paper")


def test_lyapunov_needs_a_fixed_base(talos):
    from jacomp.sim.loop import SimulationLog

    with pytest.raises(jc.RobotModelError, match="fixed-base"):
        zeros = np.zeros((1, talos.n_joints))
        log = SimulationLog(talos.joint_names, np.zeros(1), zeros, zeros, zeros, zeros, zeros, talos.q0[None])
        lyapunov_series(talos, log, K_P=1.0, K_D=1.0)
