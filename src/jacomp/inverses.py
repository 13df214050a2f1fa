"""Inverses of the stacked Jacobian: Moore–Penrose pseudoinverse (eq. 2) and SR-inverse (eq. 16).

Both solve with a Cholesky factorisation of the m x m matrix J J^T (+ k I), never an explicit
inverse. The condition number of J J^T (+ k I) is LAPACK's 1-norm estimate from that factor
(``dpocon``), which costs O(m^2) and is within a factor m of the 2-norm value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import blas, lapack

from ._validation import MAX_K, is_float_array, non_negative, positive
from .errors import JacompError, NonFiniteValue, ShapeMismatch, SingularJacobian

__all__ = [
    "DEFAULT_K",
    "DEFAULT_MAX_CONDITION",
    "Inverse",
    "InverseSolution",
    "PseudoInverse",
    "SRInverse",
    "pseudoinverse",
    "sr_inverse",
]

DEFAULT_MAX_CONDITION = 1e12
"""Largest cond(J J^T) the pseudoinverse accepts, i.e. cond(J) up to 1e6."""

DEFAULT_K = 1e-4
"""SR-inverse weighting k: the trade-off the paper recommends (Sec. V, Figs. 9–10)."""


class InverseSolution(NamedTuple):
    """q̇_c = J^# rhs (or J^* rhs) with the conditioning of the factorised matrix."""

    v: NDArray[np.float64]
    """The joint velocities J^# rhs (n,), rad/s (m/s for a prismatic joint) for rhs in m/s, rad/s."""
    condition: float
    """Estimated cond(J J^T + k I), inf when it is singular."""
    k: float
    """The weighting used (0 for the pseudoinverse)."""


class Inverse(Protocol):
    """What the compensator needs from an inverse: q̇ = J^inv rhs for J (m, n), rhs (m,)."""

    def solve(self, jacobian: NDArray[np.float64], rhs: NDArray[np.float64]) -> InverseSolution:
        """q̇ = J^inv rhs (n,) for J (m, n) and rhs (m,), with the estimated condition number of the solve."""


@lru_cache(maxsize=64)
def _scaled_identity(m: int, k: float) -> NDArray[np.float64]:
    """k I (m, m) in Fortran order, read-only: BLAS takes a copy."""
    identity = np.asfortranarray(k * np.eye(m))
    identity.flags.writeable = False
    return identity


def _factor(
    jacobian: NDArray[np.float64], k: float, rhs: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """y = G^-1 rhs for G = J J^T + k I, and the estimate of cond(G) (inf when singular).

    On the compensator's hot path: each NumPy or LAPACK call costs about a microsecond for
    these small matrices, so the number of calls matters more than their flops. The f2py
    wrappers take their arguments positionally here because parsing keywords costs more.
    """
    # G = J J^T + k I in one call: dgemm(alpha, a, b, beta, c, trans_a, trans_b) with a = b = J^T,
    # which for a C-ordered J is Fortran-ordered (no copy); G comes in the order LAPACK takes
    k_identity = _scaled_identity(jacobian.shape[0], k)
    gram = blas.dgemm(1.0, jacobian.T, jacobian.T, 1.0, k_identity, 1, 0)
    norm = lapack.dlange("1", gram)
    chol, y, info = lapack.dposv(gram, rhs, 0, 1)  # upper Cholesky factor and solve, in place
    if info != 0 or not math.isfinite(norm):
        return y, math.inf
    rcond, _ = lapack.dpocon(chol, norm)
    return y, (1.0 / rcond if rcond > 0.0 else math.inf)


def _check_matrix(jacobian: ArrayLike) -> NDArray[np.float64]:
    if np.iscomplexobj(jacobian):
        raise ShapeMismatch("the Jacobian has complex entries: expected a real matrix (m, n)")
    try:
        jacobian = np.asarray(jacobian, dtype=np.float64)
    except (TypeError, ValueError):
        raise ShapeMismatch(f"expected a Jacobian of numbers (m, n), got {jacobian!r}") from None
    if jacobian.ndim != 2 or jacobian.shape[0] == 0 or jacobian.shape[0] > jacobian.shape[1]:
        raise ShapeMismatch(f"expected a Jacobian of shape (m, n) with 1 <= m <= n, got {jacobian.shape}")
    if not np.isfinite(jacobian).all():
        raise NonFiniteValue("the Jacobian has NaN or Inf entries")
    largest = float(np.max(np.abs(jacobian)))
    with np.errstate(over="ignore"):
        if not math.isfinite(largest * largest * jacobian.shape[1]):
            raise NonFiniteValue(
                f"the Jacobian's entries are too large (largest {largest:.3g}): J J^T overflows to a "
                f"non-finite value"
            )
    return jacobian


def _check_rhs(jacobian: NDArray[np.float64], rhs: ArrayLike) -> NDArray[np.float64]:
    """The right-hand side as a finite vector (m,): checked in one comparison and one dot
    product when it already is one (the compensator's hot path)."""
    m = jacobian.shape[0] if getattr(jacobian, "ndim", 0) == 2 else -1
    if is_float_array(rhs, (m,)):
        if math.isfinite(rhs.dot(rhs)):
            return rhs
    if np.iscomplexobj(rhs):
        raise ShapeMismatch("rhs: expected real numbers, got complex values")
    try:
        array = np.asarray(rhs, dtype=np.float64)
    except (TypeError, ValueError):
        raise ShapeMismatch(f"rhs: expected a vector of {m} numbers, got {rhs!r}") from None
    if array.shape != (m,):
        raise ShapeMismatch(f"rhs: expected shape ({m},) for a Jacobian of {m} rows, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise NonFiniteValue(f"rhs: NaN or Inf at index {np.flatnonzero(~np.isfinite(array)).tolist()}")
    return array


def _singular(jacobian: NDArray[np.float64], condition: float, limit: float) -> JacompError:
    """The error for a failed factorisation: bad entries of J when that is the cause, else
    `SingularJacobian`."""
    try:
        _check_matrix(jacobian)
    except JacompError as exc:
        return exc
    return SingularJacobian(condition, limit)


@dataclass(frozen=True)
class PseudoInverse:
    """J^# = J^T (J J^T)^-1, eq. (2); raises `SingularJacobian` beyond ``max_condition``."""

    max_condition: float = DEFAULT_MAX_CONDITION

    def __post_init__(self) -> None:
        positive(self.max_condition, "max_condition")

    def solve(self, jacobian: NDArray[np.float64], rhs: NDArray[np.float64]) -> InverseSolution:
        """q̇ = J^# rhs (n,) for J (m, n), rhs (m,), with J^# the pseudoinverse of eq. (2)."""
        rhs = _check_rhs(jacobian, rhs)
        y, condition = _factor(jacobian, 0.0, rhs)
        if condition > self.max_condition:
            raise _singular(jacobian, condition, self.max_condition)
        return InverseSolution(y.dot(jacobian), condition, 0.0)  # y^T J = (J^T y)^T

    def matrix(self, jacobian: ArrayLike) -> NDArray[np.float64]:
        """The pseudoinverse J^# = J^T (J J^T)^-1 (n, m) of J (m, n), eq. (2)."""
        jacobian = _check_matrix(jacobian)
        x, condition = _factor(jacobian, 0.0, jacobian)
        if condition > self.max_condition:
            raise SingularJacobian(condition, self.max_condition)
        return x.T


@dataclass(frozen=True)
class SRInverse:
    """J^* = J^T (J J^T + k I)^-1, eq. (16), the solution of (15) with W = I; k >= 0.

    With k = 0 it is the pseudoinverse, and it raises `SingularJacobian` when J J^T is singular.
    """

    k: float = DEFAULT_K

    def __post_init__(self) -> None:
        non_negative(self.k, "k (SR-inverse weighting)", high=MAX_K)

    def solve(self, jacobian: NDArray[np.float64], rhs: NDArray[np.float64]) -> InverseSolution:
        """q̇ = J^* rhs (n,) for J (m, n), rhs (m,), with J^* the SR-inverse of eq. (16)."""
        rhs = _check_rhs(jacobian, rhs)
        y, condition = _factor(jacobian, self.k, rhs)
        if math.isinf(condition):
            raise _singular(jacobian, condition, math.inf)
        return InverseSolution(y.dot(jacobian), condition, self.k)  # y^T J = (J^T y)^T

    def matrix(self, jacobian: ArrayLike) -> NDArray[np.float64]:
        """The SR-inverse J^* = J^T (J J^T + k I)^-1 (n, m) of J (m, n), eq. (16)."""
        jacobian = _check_matrix(jacobian)
        x, condition = _factor(jacobian, self.k, jacobian)
        if math.isinf(condition):
            raise SingularJacobian(condition, math.inf)
        return x.T


def pseudoinverse(
    jacobian: ArrayLike, *, max_condition: float = DEFAULT_MAX_CONDITION
) -> NDArray[np.float64]:
    """Moore–Penrose pseudoinverse J^# = J^T (J J^T)^-1 of a full-row-rank J (m, n), eq. (2)."""
    return PseudoInverse(max_condition).matrix(jacobian)


def sr_inverse(jacobian: ArrayLike, *, k: float = DEFAULT_K) -> NDArray[np.float64]:
    """Singularity-robust inverse J^* = J^T (J J^T + k I)^-1, eq. (16)."""
    return SRInverse(k).matrix(jacobian)
