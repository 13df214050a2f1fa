"""ZMP preview control (Kajita 2003): gains by the Riccati equation, tracking in numbers, errors."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from jacomp.errors import InvalidParameter, NonFiniteValue, ShapeMismatch
from jacomp.trajectory.preview import PreviewController, PreviewResult, cart_table_zmp

Z_C = 0.814  # Kajita's HRP-2 CoM height in m
G = 9.81


def augmented(pc: PreviewController) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Katayama's augmented system [e; Δx] and its weight, built independently of the module."""
    At = np.zeros((4, 4))
    At[0, 0] = 1.0
    At[0, 1:] = pc.C @ pc.A
    At[1:, 1:] = pc.A
    Bt = np.r_[pc.C @ pc.B, pc.B][:, None]
    Qt = np.diag([pc.Qe, pc.Qx, pc.Qx, pc.Qx])
    return At, Bt, Qt


def footstep_reference(dt: float, *, stand: float = 2.0, steps: int = 10) -> np.ndarray:
    """ZMP (N, 2): stand at (0, 0), then a footstep every 0.5 s (x += 0.1 m, y = ±0.05 m) with
    0.1 s linear transitions, then back to the centre line and hold for 2 s."""
    targets = [(0.1 * i, 0.05 * (-1) ** i) for i in range(steps)] + [(0.1 * (steps - 1), 0.0)]
    t = np.arange(round((stand + 0.5 * steps + 2.0) / dt)) * dt
    ref = np.zeros((t.size, 2))
    previous = np.zeros(2)
    for i, target in enumerate(np.array(targets)):
        ramp = np.clip((t - stand - 0.5 * i) / 0.1, 0.0, 1.0)[:, None]
        ref += ramp * (target - previous)
        previous = target
    return ref


def test_cart_table_discretisation_is_exact():
    pc = PreviewController(com_height=Z_C, T=0.005)
    continuous = np.zeros((4, 4))  # jerk-driven triple integrator [c, ċ, c̈ | u]
    continuous[0, 1] = continuous[1, 2] = continuous[2, 3] = 1.0
    discrete = scipy.linalg.expm(continuous * 0.005)
    np.testing.assert_allclose(pc.A, discrete[:3, :3], rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(pc.B, discrete[:3, 3], rtol=1e-12, atol=1e-20)
    np.testing.assert_allclose(pc.C, [1.0, 0.0, -Z_C / G])


def test_gains_match_riccati_iteration_and_reference_values():
    # Kajita's case: dt = 5 ms, z_c = 0.814 m, Qe = 1, Qx = 0, R = 1e-6.
    pc = PreviewController(com_height=Z_C, T=0.005)
    At, Bt, Qt = augmented(pc)
    P = Qt.copy()  # Riccati difference equation iterated to its fixed point, no scipy solver
    for _ in range(20000):
        K = np.linalg.solve(pc.R + Bt.T @ P @ Bt, Bt.T @ P @ At)
        P_next = Qt + At.T @ P @ At - At.T @ P @ Bt @ K
        if np.abs(P_next - P).max() <= 1e-13 * np.abs(P_next).max():
            break
        P = P_next
    else:
        pytest.fail("Riccati iteration did not converge")
    np.testing.assert_allclose([pc.Gi, *pc.Gx], K[0], rtol=1e-8)
    # Values of this implementation, pinned against regressions (agree with the iteration above).
    np.testing.assert_allclose(pc.Gi, 618.7016, rtol=1e-6)
    np.testing.assert_allclose(pc.Gx, [72719.44, 21549.60, 177.0127], rtol=1e-6)


@pytest.mark.parametrize("dt", [0.004, 0.005, 0.01])
def test_riccati_solution_properties(dt):
    pc = PreviewController(com_height=Z_C, T=dt)
    At, Bt, Qt = augmented(pc)
    P = scipy.linalg.solve_discrete_are(At, Bt, Qt, np.array([[pc.R]]))
    S = pc.R + (Bt.T @ P @ Bt)[0, 0]
    residual = At.T @ P @ At - P - At.T @ P @ Bt @ Bt.T @ P @ At / S + Qt
    assert np.abs(residual).max() < 1e-9 * np.abs(P).max()
    np.testing.assert_allclose([pc.Gi, *pc.Gx], (Bt.T @ P @ At)[0] / S, rtol=1e-9)
    closed = At - Bt @ np.r_[pc.Gi, pc.Gx][None, :]
    eigenvalues = np.abs(np.linalg.eigvals(closed))
    assert eigenvalues.max() < 1.0
    # Cheap control mirrors the cart-table's unstable pole: the slowest mode is exp(-ω dt).
    omega = np.sqrt(G / Z_C)
    np.testing.assert_allclose(eigenvalues.max(), np.exp(-omega * dt), rtol=1e-5)


@pytest.mark.parametrize("dt", [0.004, 0.005, 0.01])
def test_preview_gains_decay(dt):
    pc = PreviewController(com_height=Z_C, T=dt)
    assert pc.preview_steps == round(1.6 / dt)
    assert pc.Gd.shape == (pc.preview_steps,)
    np.testing.assert_allclose(pc.Gd[0], -pc.Gi, rtol=1e-12)
    assert np.all(pc.Gd < 0.0)
    peak = int(np.argmax(np.abs(pc.Gd)))
    assert np.all(np.diff(np.abs(pc.Gd[peak:])) < 0.0)
    # The tail decays like the slowest closed-loop mode: |Gd(N_L)| is 0.8 % of |Gd(1)| at 1.6 s.
    np.testing.assert_allclose(pc.Gd[-1] / pc.Gd[-2], np.exp(-np.sqrt(G / Z_C) * dt), rtol=1e-5)
    assert abs(pc.Gd[-1]) < 1e-2 * abs(pc.Gd[0])
    longer = PreviewController(com_height=Z_C, T=dt, preview_time=2.5)
    assert abs(longer.Gd[-1]) < 1e-3 * abs(longer.Gd[0])


def test_preview_gains_sum_to_state_gain_for_a_long_horizon():
    # Over an infinite horizon Σ Gd = -Gx[0]: a CoM at rest over a constant reference stays there.
    pc = PreviewController(com_height=Z_C, T=0.005, preview_time=6.0)
    assert abs(pc.Gx[0] + pc.Gd.sum()) < 1e-6 * pc.Gx[0]


def test_step_is_tracked_with_preview_and_no_steady_state_error():
    pc = PreviewController(com_height=Z_C)  # dt = 4 ms
    n, k_step = 2500, 1250
    step = np.array([0.1, 0.05])
    ref = np.zeros((n, 2))
    ref[k_step:] = step
    result = pc.track(ref)
    assert isinstance(result, PreviewResult)
    for array in result:
        assert array.shape == (n, 2)
    # The step enters the preview window N_L samples ahead; before that nothing moves.
    first_seen = k_step - pc.preview_steps
    assert np.all(result.com[:first_seen] == 0.0)
    # Preview effect: 0.3 s before the step the CoM has covered more than 10 % of it (17.7 %).
    before = k_step - round(0.3 / pc.T)
    assert np.all(result.com[before] > 0.1 * step)
    assert np.all(result.com[k_step - 1] < step)
    # Zero steady-state error (integral action): 1 s after the step settled.
    assert np.abs(result.zmp[-250:] - step).max() < 1e-6
    assert np.abs(result.com[-1] - step).max() < 1e-6
    assert np.abs(result.com_velocity[-1]).max() < 1e-6


@pytest.mark.parametrize(("dt", "bound"), [(0.004, 5e-3), (0.005, 5e-3), (0.01, 6e-3)])
def test_footstep_reference_is_tracked_within_millimetres(dt, bound):
    # Found: max |p - p_ref| = 2.9 mm (4 ms), 3.2 mm (5 ms), 4.0 mm (10 ms), at the ZMP transitions.
    ref = footstep_reference(dt)
    result = PreviewController(com_height=Z_C, T=dt).track(ref)
    error = np.abs(result.zmp - ref)
    assert error.max() < bound
    # At rest over the final ZMP after the 2 s hold (found 2e-5 m, 7e-5 m/s).
    np.testing.assert_allclose(result.com[-1], ref[-1], atol=2e-4)
    assert np.abs(result.com_velocity[-1]).max() < 5e-4
    assert np.abs(result.com_acceleration[-1]).max() < 5e-3
    assert error[-1].max() < 1e-6


def test_cart_table_zmp_of_the_result_is_its_zmp():
    result = PreviewController(com_height=Z_C).track(footstep_reference(0.004))
    zmp = cart_table_zmp(result.com, result.com_acceleration, com_height=Z_C)
    np.testing.assert_allclose(zmp, result.zmp, atol=1e-12)
    # The CoM velocity and acceleration are those of the position (finite differences).
    np.testing.assert_allclose(np.gradient(result.com, 0.004, axis=0), result.com_velocity, atol=1e-3)


def test_longer_preview_reduces_tracking_error():
    ref = footstep_reference(0.005)
    errors = [
        np.abs(PreviewController(com_height=Z_C, T=0.005, preview_time=t).track(ref).zmp - ref).max()
        for t in (0.4, 0.8, 1.2, 1.6)
    ]  # found 52, 13, 4.3, 3.2 mm
    assert np.all(np.diff(errors) < 0.0)
    assert errors[0] > 3 * errors[-1]


def test_result_does_not_depend_on_the_origin():
    pc = PreviewController(com_height=Z_C)
    ref = footstep_reference(0.004)
    shift = np.array([3.0, -2.0])
    base, shifted = pc.track(ref), pc.track(ref + shift)
    np.testing.assert_allclose(shifted.com, base.com + shift, atol=1e-12)
    np.testing.assert_allclose(shifted.zmp, base.zmp + shift, atol=1e-12)
    # Standing far from the origin over a constant reference: exactly at rest.
    still = pc.track(np.tile(shift, (500, 1)))
    assert np.all(still.com == shift) and np.all(still.com_velocity == 0.0)


def test_one_axis_reference_matches_the_two_axis_result():
    pc = PreviewController(com_height=Z_C)
    ref = footstep_reference(0.004)
    both = pc.track(ref)
    single = pc.track(ref[:, 1])
    for one, two in zip(single, both):
        assert one.shape == (ref.shape[0], 1)
        np.testing.assert_allclose(one[:, 0], two[:, 1], atol=1e-15)
    np.testing.assert_allclose(pc.track(ref[:, 1], com0=0.0).com, single.com, atol=1e-15)


def test_initial_com_offset_converges():
    pc = PreviewController(com_height=Z_C)
    ref = np.zeros((1500, 2))
    result = pc.track(ref, com0=[0.02, -0.01])
    np.testing.assert_allclose(result.com[0], [0.02, -0.01])
    assert result.com_velocity[0].tolist() == [0.0, 0.0]
    assert np.abs(result.zmp[-1]).max() < 1e-4
    assert np.abs(result.com[-1]).max() < 1e-4


def test_controller_is_frozen_and_gains_read_only():
    pc = PreviewController(com_height=1)
    assert isinstance(pc.com_height, float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        pc.T = 0.01  # type: ignore[misc]
    with pytest.raises(ValueError):
        pc.Gd[0] = 0.0
    assert pc == PreviewController(com_height=1.0)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"com_height": 0.0},
        {"com_height": -0.8},
        {"com_height": float("nan")},
        {"com_height": Z_C, "T": 0.0},
        {"com_height": Z_C, "T": float("inf")},
        {"com_height": Z_C, "R": 0.0},
        {"com_height": Z_C, "Qe": 0.0},
        {"com_height": Z_C, "Qx": -1.0},
        {"com_height": Z_C, "gravity": -9.81},
        {"com_height": Z_C, "preview_time": 0.0},
        {"com_height": Z_C, "preview_time": 0.001},  # less than one sample
    ],
)
def test_invalid_parameters_raise(kwargs):
    with pytest.raises(InvalidParameter):
        PreviewController(**kwargs)


def test_com_height_is_keyword_only_for_cart_table_zmp():
    with pytest.raises(TypeError):
        cart_table_zmp(np.zeros(3), np.zeros(3), Z_C)  # type: ignore[misc]
    with pytest.raises(InvalidParameter):
        cart_table_zmp(np.zeros(3), np.zeros(3), com_height=0.0)


@pytest.mark.parametrize(
    "ref", [np.zeros((10, 3)), np.zeros((10, 2, 1)), np.zeros((0, 2)), np.zeros(()), [[0.0, 1.0], [0.0]]]
)
def test_wrong_reference_shapes_raise(ref):
    with pytest.raises(ShapeMismatch, match="expected"):
        PreviewController(com_height=Z_C).track(ref)


def test_wrong_shapes_raise_shape_mismatch():
    pc = PreviewController(com_height=Z_C)
    with pytest.raises(ShapeMismatch, match=r"expected 2 values, got 3"):
        pc.track(np.zeros((10, 2)), com0=[0.0, 0.0, 0.0])
    with pytest.raises(ShapeMismatch):
        pc.track(np.zeros(10), com0=[0.0, 0.0])
    with pytest.raises(ShapeMismatch, match=r"expected shape \(5, 2\)"):
        cart_table_zmp(np.zeros((5, 2)), np.zeros((5, 1)), com_height=Z_C)


def test_non_finite_inputs_raise():
    pc = PreviewController(com_height=Z_C)
    ref = np.zeros((10, 2))
    ref[4, 1] = np.nan
    with pytest.raises(NonFiniteValue, match=r"\[4, 1\]"):
        pc.track(ref)
    with pytest.raises(NonFiniteValue):
        pc.track(np.zeros((10, 2)), com0=[np.inf, 0.0])
    with pytest.raises(NonFiniteValue):
        cart_table_zmp([0.0, np.nan], [0.0, 0.0], com_height=Z_C)
