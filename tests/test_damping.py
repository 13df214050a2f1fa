"""Damping policies: their formulas, their limits, and their use in the compensator."""

import math

import numpy as np
import pytest

import jacomp as jc
from jacomp.damping import ManipulabilityDamping, SelectivelyDampedLS, SigmaMinDamping, manipulability


def _jacobian(sigma, rng):
    U, _ = np.linalg.qr(rng.standard_normal((len(sigma), len(sigma))))
    V, _ = np.linalg.qr(rng.standard_normal((6, len(sigma))))
    return U @ np.diag(sigma) @ V.T


def test_manipulability_damping_formula(rng):
    J = _jacobian([1.0, 0.1], rng)
    assert manipulability(J) == pytest.approx(0.1)
    far = ManipulabilityDamping(w0=0.05, k0=1e-3)
    assert far.damping(J) == 0.0
    near = ManipulabilityDamping(w0=0.4, k0=1e-3)
    assert near.damping(J) == pytest.approx(1e-3 * (1 - 0.1 / 0.4) ** 2)
    rhs = rng.standard_normal(2)
    np.testing.assert_allclose(near.solve(J, rhs).v, jc.SRInverse(near.damping(J)).solve(J, rhs).v)


def test_sigma_min_damping_formula(rng):
    J = _jacobian([1.0, 0.02], rng)
    assert SigmaMinDamping(epsilon=0.01, k_max=1e-3).damping(J) == 0.0
    policy = SigmaMinDamping(epsilon=0.04, k_max=1e-3)
    assert policy.damping(J) == pytest.approx((1 - 0.25) * 1e-3)
    assert policy.solve(J, np.ones(2)).k == pytest.approx(0.75e-3)


def test_sdls_is_the_pseudoinverse_for_small_steps_and_clamps_large_ones(rng):
    J = _jacobian([1.0, 0.5], rng)
    rhs = 0.01 * rng.standard_normal(2)
    sdls = SelectivelyDampedLS(T=0.004)
    np.testing.assert_allclose(sdls.solve(J, rhs).v, np.linalg.pinv(J) @ rhs, atol=1e-12)
    near_singular = _jacobian([1.0, 1e-5], rng)
    huge = sdls.solve(near_singular, np.array([0.0, 1.0]) @ np.eye(2) * 10.0)
    assert np.abs(huge.v * 0.004).max() <= math.pi / 4 + 1e-12  # at most γ_max per sample
    assert np.abs(np.linalg.pinv(near_singular) @ [0.0, 10.0]).max() * 0.004 > 100


@pytest.mark.slow
@pytest.mark.parametrize(
    "policy",
    [
        ManipulabilityDamping(w0=0.5, k0=1e-2),
        SigmaMinDamping(epsilon=0.3, k_max=1e-2),
        SelectivelyDampedLS(T=0.004),
    ],
    ids=["nakamura", "chiaverini", "sdls"],
)
def test_policies_drive_the_compensator_and_stay_bounded_at_a_singularity(scara, policy):
    """Kinematic loop: a reachable target is reached, an unreachable one stretches the chain."""
    for target, reachable in (([2.2, 0.0], True), ([8.0, 0.0], False)):
        foot = jc.FrameTask(scara, "foot", axes="xy", gain_p=2.0, gain_d=0.0)
        foot.set_target(target)
        # the raw method at a singularity: no joint limits in the way (they are tested apart)
        comp = jc.Compensator(scara, [foot], inverse=policy, limits=jc.JointLimits.unbounded(scara))
        q = scara.q0.copy()
        peak = 0.0
        for _ in range(1500):
            correction = comp.step(q_t=scara.q0, v_t=np.zeros(4), q_a=q, v_a=np.zeros(4))
            q = correction.q_d
            peak = max(peak, correction.v_c_norm)
        reach = scara.frame_placement(q, "foot").translation[:2]
        if reachable:
            np.testing.assert_allclose(reach, target, atol=1e-4)
        else:
            assert np.linalg.norm(reach) == pytest.approx(4.0, abs=1e-2)
            assert peak < 250.0  # the pseudoinverse raises SingularJacobian on this path


def test_invalid_policy_parameters():
    with pytest.raises(jc.InvalidParameter, match="w0"):
        ManipulabilityDamping(w0=0.0, k0=1e-3)
    with pytest.raises(jc.InvalidParameter, match="k_max"):
        SigmaMinDamping(epsilon=0.1, k_max=-1.0)
    with pytest.raises(jc.InvalidParameter, match="gamma_max"):
        SelectivelyDampedLS(T=0.004, gamma_max=0.0)


def test_vectorised_comparison_equals_per_sample_solves(rng):
    from jacomp.analysis import conditioning as cond
    from jacomp.analysis.trajectory_analysis import compare_damping

    J = np.array([_jacobian([1.0, s], rng) for s in np.geomspace(1.0, 1e-3, 40)])
    series = cond.decompose(J)
    policies = {
        "fixed": jc.SRInverse(1e-4),
        "nakamura": ManipulabilityDamping(w0=0.05, k0=1e-3),
        "chiaverini": SigmaMinDamping(epsilon=0.05, k_max=1e-3),
    }
    fast = compare_damping(J, series, policies, speed=0.1)
    for name, policy in policies.items():
        for i in (0, 20, 39):
            xdot = 0.1 * series.U[i, :, -1]
            v = policy.solve(J[i], xdot).v
            assert fast[name].gain[i] == pytest.approx(np.linalg.norm(v) / 0.1, rel=1e-9)
            assert fast[name].error[i] == pytest.approx(
                np.linalg.norm(J[i] @ v - xdot) / 0.1, rel=1e-6, abs=1e-12
            )
    # adaptive damping acts only near the singularity: exact far from it, more damped than k = 1e-4 near it
    for adaptive in ("nakamura", "chiaverini"):
        assert fast[adaptive].error[0] == 0.0 and fast[adaptive].k[0] == 0.0
        assert fast[adaptive].gain[-1] < fast["fixed"].gain[-1] < 1e3  # 1/σ_m = 1000 undamped
