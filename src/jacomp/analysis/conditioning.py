"""Conditioning of the inverse Jacobian along a trajectory (Sec. IV-A, Sec. V).

The input is a stack ``J`` of shape (N, m, n), m <= n: the task Jacobian at N samples of a
trajectory taken every T seconds. One batched SVD, ``J = U diag(sigma) V^T``, is computed by
`decompose` and every measure is read from it, vectorised over the N samples:

- the singular values of the pseudoinverse ``J^# = V diag(1/sigma) U^T`` (eqs. 3-4) and its
  condition number kappa (eq. 5, Figs. 6-7), which equals cond(J);
- the difference measure Delta between consecutive samples of J^# (eq. 6, Fig. 8);
- for an SR weighting k, the condition number of the SR-inverse ``J^* = J^T (J J^T + k I)^-1``
  (eq. 16, Fig. 9) and its error measure Gamma (eq. 17, Fig. 10);
- `recommend_k`, a rule that picks k from candidates (below).

Notation. The paper decomposes J^# itself, ``J^# = U Sigma V^*`` (eq. 3), so its U (n x n) and
V (m x m) are this module's ``V`` and ``U``, and its sigma_i is 1 / sigma_(m+1-i) here: the
paper's sigma_1 and sigma_m are ``pinv_singular_values(s)[:, 0]`` and ``[:, -1]``.

Units. sigma carries the units of J (m/rad for position rows), J^# and Delta the inverse units
(rad/m), and k those of sigma^2 (m^2/rad^2). kappa, kappa(J^*) and Gamma are dimensionless.

Rank. Sec. IV-A assumes full rank m. At a sample where sigma_m(J) is 0, kappa and the largest
singular value of J^# are inf, flagging the singularity. `pseudoinverses` (and so Delta) returns
the Moore–Penrose pseudoinverse there: singular values at or below ``max(m, n) * eps *
sigma_1`` (NumPy's rank tolerance) count as zero, which keeps J^# finite, and Gamma for k = 0
counts the lost directions in the same way.

Choosing k (`recommend_k`). k trades accuracy, Gamma (eq. 17), against robustness, kappa(J^*)
(Fig. 9); the paper settles on k = 1e-4 by looking at Figs. 9-10. The rule made explicit here:

    the largest candidate k whose Gamma stays within ``gamma_budget`` on at least
    ``percentile`` % of the samples (the percentile of Gamma along the trajectory is within
    the budget). If no candidate does, the smallest candidate is returned and ``rule`` says so.

Defaults: ``gamma_budget = 0.05`` on ``percentile = 95`` % of the samples. J J^* - I is the
task-space error per unit of commanded task velocity, since J q̇ = J J^* ẋ_c. Gamma is the sum of
the absolute entries of that matrix, so it bounds the error's 1-, 2- and inf-norms:
``||J J^* ẋ_c - ẋ_c|| <= Gamma ||ẋ_c||``. A budget of 0.05 means the SR-inverse moves the task
coordinates within 5 % of the commanded motion, the exact pseudoinverse motion.

The percentile is below 100 on purpose. Gamma >= k / (sigma_m^2 + k), so wherever Gamma <= 0.05
we have k <= 0.053 sigma_m^2. There J^* is within about 5 % of J^# and kappa(J^*) is at most
about 5 % better than kappa. A worst-case rule (``percentile=100``) therefore returns a k that
changes nothing at the near-singular samples, which are the ones the SR-inverse is for. With 95
the chosen k keeps the pseudoinverse's accuracy on 95 % of the trajectory and gives it up on
the most ill-conditioned 5 %, where it bounds the gain: ``||J^*|| <= 1 / (2 sqrt(k))``.
``percentile=100`` still gives the worst-case rule when that is what is wanted.

kappa(J^*) is not monotone in k. Each singular value sigma / (sigma^2 + k) peaks at
sigma = sqrt(k), so kappa(J^*) falls from kappa at k = 0 to about 1 near k = sigma_1 sigma_m. It
then climbs back toward kappa as k grows (J^* -> J^T / k). That is why the rule bounds Gamma and
reports kappa(J^*) in its table, and does not maximise k blindly.
"""

from __future__ import annotations

import operator
from collections.abc import Sequence
from typing import NamedTuple, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import non_negative, positive
from ..errors import InvalidParameter, NonFiniteValue, ShapeMismatch

__all__ = [
    "DEFAULT_GAMMA_BUDGET",
    "DEFAULT_PERCENTILE",
    "DEFAULT_SEPARATION",
    "JacobianSeries",
    "KCandidate",
    "KRecommendation",
    "Summary",
    "condition",
    "decompose",
    "difference_measure",
    "pinv_singular_values",
    "pseudoinverses",
    "recommend_k",
    "sr_condition",
    "sr_error_measure",
    "summary",
    "weakest_direction_joints",
    "worst_instants",
]

DEFAULT_GAMMA_BUDGET = 0.05
"""Accuracy budget of `recommend_k`: Gamma (eq. 17) <= 0.05, task motion within 5 % of J^#'s."""

DEFAULT_PERCENTILE = 95.0
"""Share of the samples (%) on which `recommend_k` requires the budget to hold."""

DEFAULT_SEPARATION = 0.5
"""Minimum spacing (s) of `worst_instants`: about one step of a walking gait. Peaks closer
together are usually the same pass near a singularity."""


class JacobianSeries(NamedTuple):
    """The thin SVD ``J = U diag(sigma) V^T`` of every sample, from `decompose` (read-only)."""

    sigma: NDArray[np.float64]
    """(N, m) singular values of J, decreasing along axis 1 (units of J)."""
    U: NDArray[np.float64]
    """(N, m, m) left singular vectors of J, in columns (task space)."""
    V: NDArray[np.float64]
    """(N, n, m) right singular vectors of J, in columns (joint space, thin)."""


class KCandidate(NamedTuple):
    """One row of `recommend_k`'s table: the rule's inputs for one weighting k."""

    k: float
    gamma_max: float
    """Worst Gamma (eq. 17) along the trajectory."""
    gamma_percentile: float
    """The ``percentile``-th percentile of Gamma, the value the rule compares with the budget."""
    within_budget: float
    """Fraction of the samples with Gamma <= budget, 0..1."""
    kappa_max: float
    """Worst condition number of J^* (eq. 16) along the trajectory (inf at an exact singularity)."""
    kappa_median: float
    """Median condition number of J^*."""
    meets_rule: bool
    """``gamma_percentile <= gamma_budget``."""


class KRecommendation(NamedTuple):
    """The weighting k chosen by `recommend_k`, the rule in words, and the table it was read from."""

    k: float
    rule: str
    table: tuple[KCandidate, ...]
    """One row per distinct candidate, by increasing k."""
    gamma_budget: float
    percentile: float


class Summary(TypedDict):
    """Small report of a series of values: `summary`."""

    min: float
    median: float
    max: float
    argmax: int


def decompose(J: ArrayLike) -> JacobianSeries:
    """One batched SVD of the Jacobians J (N, m, n), m <= n, along a trajectory.

    Raises `ShapeMismatch` unless J is 3-D with N >= 1 and 1 <= m <= n, and `NonFiniteValue`
    (naming the samples) if it holds NaN or Inf.
    """
    try:
        array = np.array(J, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeMismatch(
            f"J: expected a numeric array of shape (N, m, n), got {type(J).__name__}"
        ) from exc
    if array.ndim != 3 or 0 in array.shape:
        raise ShapeMismatch(
            f"J: expected a non-empty array of shape (N, m, n) (N samples of an m x n Jacobian), "
            f"got shape {array.shape}"
        )
    _, m, n = array.shape
    if m > n:
        raise ShapeMismatch(
            f"J: expected m <= n (no more task rows than joints), got m = {m} rows and n = {n} columns"
        )
    finite = np.isfinite(array).all(axis=(1, 2))
    if not finite.all():
        bad = np.flatnonzero(~finite)
        shown = ", ".join(map(str, bad[:10])) + (", ..." if bad.size > 10 else "")
        raise NonFiniteValue(f"J: NaN or Inf in {bad.size} sample(s), at indices {shown}")
    U, sigma, Vh = np.linalg.svd(array, full_matrices=False)  # (N, m, m), (N, m), (N, m, n)
    V = np.ascontiguousarray(Vh.transpose(0, 2, 1))  # (N, n, m)
    for part in (sigma, U, V):
        part.flags.writeable = False
    return JacobianSeries(sigma=sigma, U=U, V=V)


def _nonzero(series: JacobianSeries) -> NDArray[np.bool_]:
    """(N, m) mask of singular values above NumPy's rank tolerance max(m, n) eps sigma_1."""
    _, m = series.sigma.shape
    n = series.V.shape[1]
    tolerance = max(m, n) * np.finfo(np.float64).eps * series.sigma[:, :1]
    return series.sigma > tolerance


def pinv_singular_values(series: JacobianSeries) -> NDArray[np.float64]:
    """(N, m) singular values of J^#, decreasing (eqs. 3-4): sigma_i(J^#) = 1 / sigma_(m+1-i)(J).

    Column 0 is the largest gain of J^#, 1 / sigma_m(J) (inf where J is singular), column -1
    the smallest, 1 / sigma_1(J). Units: inverse of J's (rad/m for position rows).
    """
    with np.errstate(divide="ignore"):
        return 1.0 / series.sigma[:, ::-1]


def condition(series: JacobianSeries) -> NDArray[np.float64]:
    """(N,) condition number kappa = sigma_1 / sigma_m of J^# (eq. 5), equal to cond(J).

    Dimensionless, >= 1; inf where sigma_m(J) = 0.
    """
    largest, smallest = series.sigma[:, 0], series.sigma[:, -1]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(smallest > 0.0, largest / smallest, np.inf)


def pseudoinverses(series: JacobianSeries) -> NDArray[np.float64]:
    """(N, n, m) Moore–Penrose pseudoinverses J^# = V diag(1/sigma) U^T (eq. 2 for full rank).

    Singular values within NumPy's rank tolerance count as zero, as in ``np.linalg.pinv``.
    Units: inverse of J's.
    """
    with np.errstate(divide="ignore"):
        gains = np.where(_nonzero(series), 1.0 / series.sigma, 0.0)  # (N, m)
    return (series.V * gains[:, None, :]) @ series.U.transpose(0, 2, 1)


def difference_measure(series: JacobianSeries) -> NDArray[np.float64]:
    """(N,) difference measure Delta(t) = sum_ij |J^#(t) - J^#(t - T)|_ij (eq. 6, Fig. 8).

    Sample i compares J^# at samples i and i - 1, one sample period T apart. It is a change per
    sample, not a rate: divide by T for one per second. ``Delta[0] = 0`` because sample 0 has
    no previous sample. Units: those of J^# (rad/m for position rows).
    """
    pinvs = pseudoinverses(series)  # (N, n, m)
    delta = np.zeros(pinvs.shape[0])
    delta[1:] = np.abs(np.diff(pinvs, axis=0)).sum(axis=(1, 2))
    return delta


def sr_condition(series: JacobianSeries, k: float) -> NDArray[np.float64]:
    """(N,) condition number of the SR-inverse J^* = J^T (J J^T + k I)^-1 (eq. 16, Fig. 9).

    The singular values of J^* are sigma / (sigma^2 + k). They are not monotone in sigma (they
    peak at sigma = sqrt(k)), so the ratio is taken between their max and min, not the ends. k
    is in the units of sigma^2, k >= 0, and k = 0 gives kappa of J^# (eq. 5). The result is
    dimensionless, and inf where J is singular: J^* keeps the rank of J.
    """
    k = non_negative(k, "k")
    if k == 0.0:
        return condition(series)
    gains = series.sigma / (series.sigma**2 + k)  # (N, m)
    largest, smallest = gains.max(axis=1), gains.min(axis=1)
    with np.errstate(divide="ignore"):
        return np.where(smallest > 0.0, largest / smallest, np.inf)


def sr_error_measure(series: JacobianSeries, k: float) -> NDArray[np.float64]:
    """(N,) error measure Gamma = sum_ij |(J J^* - I)_ij| of the SR-inverse (eq. 17, Fig. 10).

    Computed as ``J J^* - I = -U diag(k / (sigma^2 + k)) U^T``. k >= 0 is in the units of
    sigma^2. Gamma is dimensionless: 0 for k = 0 at full rank, proportional to k for small k,
    and tending to m as k grows. It grows with k, though a sum of absolute entries can dip
    slightly along the way. It bounds the relative task-space error in the 1-, 2- and inf-norms:
    ``||(J J^* - I) x|| <= Gamma ||x||``.
    """
    k = non_negative(k, "k")
    if k == 0.0:
        shortfall = (~_nonzero(series)).astype(np.float64)  # directions J^# cannot reach
    else:
        shortfall = k / (series.sigma**2 + k)  # (N, m)
    error = (series.U * shortfall[:, None, :]) @ series.U.transpose(0, 2, 1)  # -(J J^* - I), (N, m, m)
    return np.abs(error).sum(axis=(1, 2))


def recommend_k(
    series: JacobianSeries,
    candidates: Sequence[float],
    *,
    gamma_budget: float = DEFAULT_GAMMA_BUDGET,
    percentile: float = DEFAULT_PERCENTILE,
) -> KRecommendation:
    """The SR weighting k (eq. 16) to use along this trajectory, chosen from ``candidates``.

    Rule (see the module docstring): the largest candidate whose ``percentile``-th percentile of
    Gamma (eq. 17) along the trajectory is at most ``gamma_budget``, i.e. Gamma <= budget on at
    least ``percentile`` % of the samples. If no candidate meets it, the smallest candidate is
    returned and ``rule`` says so. Candidates are SR weightings k >= 0 in the units of sigma^2;
    0 is the pseudoinverse (Gamma = 0, kappa(J^*) = kappa). Duplicates are merged. The table has
    each candidate's worst and percentile Gamma, the share of samples within budget, and the
    worst and median kappa(J^*).
    """
    try:
        ks = np.unique(np.asarray(candidates, dtype=np.float64))
    except (TypeError, ValueError) as exc:
        raise InvalidParameter(f"candidates: expected a sequence of numbers, got {candidates!r}") from exc
    if ks.ndim != 1 or ks.size == 0:
        raise InvalidParameter(f"candidates: expected a non-empty sequence of k values, got {candidates!r}")
    if not np.isfinite(ks).all() or (ks < 0.0).any():
        raise InvalidParameter(f"candidates: every k must be a finite number >= 0, got {list(candidates)}")
    gamma_budget = positive(gamma_budget, "gamma_budget")
    percentile = float(percentile)
    if not 0.0 < percentile <= 100.0:
        raise InvalidParameter(f"percentile must be in (0, 100], got {percentile}")

    rows = []
    for k in ks:  # a few candidates; every measure is vectorised over the samples
        gamma = sr_error_measure(series, k)
        kappa = sr_condition(series, k)
        # inverted_cdf: the smallest Gamma reached by at least `percentile` % of the samples,
        # so "percentile <= budget" is exactly "Gamma <= budget on >= percentile % of them".
        gamma_at_percentile = float(np.percentile(gamma, percentile, method="inverted_cdf"))
        rows.append(
            KCandidate(
                k=float(k),
                gamma_max=float(gamma.max()),
                gamma_percentile=gamma_at_percentile,
                within_budget=float(np.mean(gamma <= gamma_budget)),
                kappa_max=float(kappa.max()),
                kappa_median=float(np.median(kappa)),
                meets_rule=gamma_at_percentile <= gamma_budget,
            )
        )
    table = tuple(rows)
    meeting = [row for row in table if row.meets_rule]
    samples = series.sigma.shape[0]
    if meeting:
        best = meeting[-1]
        rule = (
            f"largest candidate k with Gamma (eq. 17) <= {gamma_budget:g} on at least {percentile:g} % "
            f"of the {samples} samples: k = {best.k:g} ({percentile:g}th percentile of Gamma "
            f"{best.gamma_percentile:.3g}, worst {best.gamma_max:.3g}; median kappa(J^*) "
            f"{best.kappa_median:.3g}); {len(meeting)} of {len(table)} candidates met the budget"
        )
        return KRecommendation(best.k, rule, table, gamma_budget, percentile)
    closest = min(table, key=lambda row: row.gamma_percentile)
    rule = (
        f"no candidate kept Gamma (eq. 17) <= {gamma_budget:g} on {percentile:g} % of the {samples} "
        f"samples (closest: k = {closest.k:g}, {percentile:g}th percentile {closest.gamma_percentile:.3g}); "
        f"returning the smallest candidate, k = {table[0].k:g}"
    )
    return KRecommendation(table[0].k, rule, table, gamma_budget, percentile)


def weakest_direction_joints(
    series: JacobianSeries, index: int, joint_names: Sequence[str], *, top: int = 3
) -> list[tuple[str, float]]:
    """The joints that dominate the weakest direction of J at sample ``index``, largest first.

    The weakest direction is the right singular vector v_m of J (for sigma_m(J)). J^# amplifies
    the task direction u_m most, with gain 1 / sigma_m, and the joint motion it produces is
    along v_m. Returns up to ``top`` pairs (joint name, |component| of the unit vector v_m). The
    sign of a singular vector is arbitrary, hence the absolute value. If sigma_m is repeated, v_m
    is not unique. ``joint_names`` names the n columns of J.
    """
    samples, n, _ = series.V.shape
    names = list(joint_names)
    if len(names) != n:
        raise ShapeMismatch(f"joint_names: expected {n} names (one per column of J), got {len(names)}")
    index = operator.index(index)
    if not -samples <= index < samples:
        raise InvalidParameter(f"index must be a sample index in [-{samples}, {samples}), got {index}")
    top = operator.index(top)
    if top < 1:
        raise InvalidParameter(f"top must be at least 1, got {top}")
    weights = np.abs(series.V[index, :, -1])  # (n,), unit norm
    order = np.argsort(-weights, kind="stable")[:top]
    return [(names[i], float(weights[i])) for i in order]


def _as_series(values: ArrayLike, name: str) -> NDArray[np.float64]:
    """A non-empty 1-D float array without NaN (inf is allowed: kappa at a singularity)."""
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 1 or array.size == 0:
        raise ShapeMismatch(f"{name}: expected a non-empty 1-D array, got shape {array.shape}")
    if np.isnan(array).any():
        raise NonFiniteValue(f"{name}: NaN at indices {np.flatnonzero(np.isnan(array))[:10].tolist()}")
    return array


def summary(values: ArrayLike) -> Summary:
    """Minimum, median, maximum and the index of the maximum (first one) of a 1-D series."""
    array = _as_series(values, "values")
    return Summary(
        min=float(array.min()),
        median=float(np.median(array)),
        max=float(array.max()),
        argmax=int(np.argmax(array)),
    )


def worst_instants(
    values: ArrayLike, t: ArrayLike, *, count: int = 3, separation: float = DEFAULT_SEPARATION
) -> list[int]:
    """Indices of the ``count`` largest values whose times are at least ``separation`` s apart.

    Greedy, largest value first: each pick excludes the samples closer than ``separation``
    seconds to it. ``t`` (s) holds the time of each sample. Returns fewer than ``count`` indices
    if the trajectory is too short for them. Ties go to the earlier sample.
    """
    array = _as_series(values, "values")
    times = np.asarray(t, dtype=np.float64)
    if times.shape != array.shape:
        raise ShapeMismatch(f"t: expected {array.size} times (one per value), got shape {times.shape}")
    if not np.isfinite(times).all():
        raise NonFiniteValue(f"t: NaN or Inf at indices {np.flatnonzero(~np.isfinite(times))[:10].tolist()}")
    count = operator.index(count)
    if count < 1:
        raise InvalidParameter(f"count must be at least 1, got {count}")
    separation = non_negative(separation, "separation")
    free = np.ones(array.size, dtype=bool)
    picks: list[int] = []
    while len(picks) < count and free.any():  # at most `count` passes over the samples
        candidates = np.flatnonzero(free)
        best = int(candidates[np.argmax(array[candidates])])
        picks.append(best)
        free &= np.abs(times - times[best]) >= separation
        free[best] = False
    return picks
