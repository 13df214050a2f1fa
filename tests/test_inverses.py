"""Inverses by their defining properties (Moore–Penrose conditions, augmented least squares)."""

import itertools

import numpy as np
import pytest

import jacomp as jc
from jacomp.inverses import DEFAULT_MAX_CONDITION


@pytest.fixture
def jacobian(rng):
    return rng.standard_normal((4, 9))


def test_pseudoinverse_moore_penrose_conditions(jacobian):
    J = jacobian
    P = jc.pseudoinverse(J)
    assert P.shape == (9, 4)
    np.testing.assert_allclose(J @ P @ J, J, atol=1e-12)
    np.testing.assert_allclose(P @ J @ P, P, atol=1e-12)
    np.testing.assert_allclose((J @ P).T, J @ P, atol=1e-12)
    np.testing.assert_allclose((P @ J).T, P @ J, atol=1e-12)
    np.testing.assert_allclose(P, np.linalg.pinv(J), atol=1e-12)


def test_pseudoinverse_is_minimum_norm(jacobian, rng):
    rhs = rng.standard_normal(4)
    v = jc.PseudoInverse().solve(jacobian, rhs).v
    np.testing.assert_allclose(jacobian @ v, rhs, atol=1e-12)
    other = v + (np.eye(9) - np.linalg.pinv(jacobian) @ jacobian) @ rng.standard_normal(9)
    np.testing.assert_allclose(jacobian @ other, rhs, atol=1e-12)
    assert np.linalg.norm(v) < np.linalg.norm(other)


@pytest.mark.parametrize("k", [1e-6, 1e-4, 1e-2, 1.0])
def test_sr_inverse_solves_the_augmented_least_squares_problem(jacobian, rng, k):
    rhs = rng.standard_normal(4)
    augmented = np.vstack([jacobian, np.sqrt(k) * np.eye(9)])
    expected = np.linalg.lstsq(augmented, np.concatenate([rhs, np.zeros(9)]), rcond=None)[0]
    np.testing.assert_allclose(jc.sr_inverse(jacobian, k=k) @ rhs, expected, atol=1e-10)
    np.testing.assert_allclose(jc.SRInverse(k).solve(jacobian, rhs).v, expected, atol=1e-10)


def test_sr_inverse_tends_to_the_pseudoinverse(jacobian):
    errors = [
        np.abs(jc.sr_inverse(jacobian, k=k) - jc.pseudoinverse(jacobian)).max()
        for k in (1e-2, 1e-4, 1e-6, 1e-8)
    ]
    assert errors[-1] < 1e-7
    assert all(a > b for a, b in itertools.pairwise(errors))
    np.testing.assert_allclose(jc.sr_inverse(jacobian, k=0.0), jc.pseudoinverse(jacobian), atol=1e-12)


def test_singular_jacobian_raises_with_its_condition_number():
    J = np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])  # rank 1
    with pytest.raises(jc.SingularJacobian) as info:
        jc.pseudoinverse(J)
    assert info.value.condition > DEFAULT_MAX_CONDITION
    with pytest.raises(jc.SingularJacobian):
        jc.PseudoInverse().solve(J, np.ones(2))
    # the SR-inverse handles it
    assert np.isfinite(jc.sr_inverse(J, k=1e-4)).all()


def test_condition_limit_is_on_j_jt():
    J = np.diag([1.0, 1e-4])  # cond(J) = 1e4, cond(J J^T) = 1e8
    solution = jc.PseudoInverse().solve(np.hstack([J, np.zeros((2, 1))]), np.ones(2))
    assert solution.condition == pytest.approx(1e8, rel=1e-6)
    with pytest.raises(jc.SingularJacobian, match="1e\\+08") as info:
        jc.pseudoinverse(J, max_condition=1e7)
    assert info.value.limit == 1e7


def test_invalid_parameters():
    with pytest.raises(jc.InvalidParameter, match=">= 0"):
        jc.SRInverse(k=-1e-3)
    with pytest.raises(jc.InvalidParameter, match="positive"):
        jc.PseudoInverse(max_condition=0.0)
    with pytest.raises(jc.ShapeMismatch, match="1 <= m <= n"):
        jc.pseudoinverse(np.ones((3, 2)))


@pytest.mark.parametrize(
    ("jacobian", "message"),
    [
        (np.eye(2, 4) * (1 + 1j), "complex"),
        (np.eye(2, 4) * 1e200, "too large"),
        (np.full((2, 4), np.nan), "NaN"),
    ],
)
def test_bad_jacobians_name_the_problem(jacobian, message):
    with pytest.raises(jc.JacompError, match=message):
        jc.sr_inverse(jacobian)
    if not np.iscomplexobj(jacobian):
        with pytest.raises(jc.JacompError, match=message):
            jc.SRInverse().solve(jacobian, np.ones(2))


def test_bad_right_hand_sides_and_weightings_are_refused():
    eye = np.eye(2, 4)
    with pytest.raises(jc.NonFiniteValue, match="rhs"):
        jc.SRInverse().solve(eye, np.array([np.nan, 1.0]))
    with pytest.raises(jc.ShapeMismatch, match="rhs"):
        jc.SRInverse().solve(eye, np.ones(3))
    for k in ("x", 1e300):
        with pytest.raises(jc.InvalidParameter, match="k"):
            jc.sr_inverse(eye, k=k)
