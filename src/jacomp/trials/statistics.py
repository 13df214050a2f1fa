"""Statistics of a campaign: fall rates with Wilson intervals and the paired exact McNemar test.

Wilson, "Probable inference, the law of succession, and statistical inference", JASA 22
(1927); McNemar, Psychometrika 12 (1947), exact form: a two-sided binomial test with p = 1/2
on the discordant pairs (Fagerland, Lydersen, Laake, BMC Med. Res. Methodol. 13:91, 2013).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import NamedTuple

from .results import TrialRecord

__all__ = [
    "BAR_RATIO",
    "BAR_THRESHOLD",
    "SIGNIFICANCE",
    "ArmSummary",
    "Interval",
    "mcnemar_exact",
    "summarise_arm",
    "wilson_interval",
]

SIGNIFICANCE = 0.05
"""p below which a difference in falls counts as significant."""
BAR_THRESHOLD = 0.2
"""Issue 7's bar: where the reference falls in at least this fraction of the trials, ..."""
BAR_RATIO = 0.1
"""... the compensated walk falls at most this fraction as often."""


class Interval(NamedTuple):
    """A confidence interval [low, high] of a proportion."""

    low: float
    high: float


def wilson_interval(successes: int, n: int, *, confidence: float = 0.95) -> Interval:
    """Wilson score interval of a binomial proportion ``successes`` / ``n``."""
    if n <= 0:
        return Interval(math.nan, math.nan)
    z = statistics.NormalDist().inv_cdf(0.5 + confidence / 2)
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return Interval(max(0.0, centre - half), min(1.0, centre + half))


def mcnemar_exact(b: int, c: int) -> float:
    """Two-sided exact McNemar p from the discordant pair counts ``b`` and ``c``.

    P(X <= min(b, c)) doubled, X ~ Binomial(b + c, 1/2), at most 1; 1 without discordant pairs.
    """
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(Fraction(math.comb(n, k)) for k in range(min(b, c) + 1)) / 2**n
    return float(min(Fraction(1), 2 * tail))


@dataclass(frozen=True)
class ArmSummary:
    """One controller at one level. Distances in m, times in s; CoM error and ZMP margin are
    over the trials that stayed up, the time of fall over those that fell."""

    trials: int
    falls: int
    fall_rate: float
    fall_rate_ci95: Interval
    errors: int
    """Trials whose controller raised an error (counted as falls)."""
    com_error_median: float | None
    com_error_worst: float | None
    zmp_margin_median: float | None
    """Median over the trials of each trial's worst ZMP margin."""
    zmp_margin_worst: float | None
    fall_time_median: float | None
    mcnemar_p: float | None = None
    """Paired exact test against the reference (None for the reference itself)."""
    discordant: tuple[int, int] | None = None
    """(reference fell only, this controller fell only) over the paired trials."""
    worse: bool | None = None
    """Significantly more falls than the reference."""
    bar_met: bool | None = None
    """Issue 7's bar: not worse, and where the reference falls in >= 20 % of the trials, at
    most a tenth as many falls."""


def summarise_arm(records: Sequence[TrialRecord], reference: Sequence[TrialRecord] | None) -> ArmSummary:
    """The summary of one controller's ``records`` at one level, paired with ``reference``'s."""
    falls = sum(r.fell for r in records)
    up = [r for r in records if not r.fell]
    worst_margins = _values(up, "worst_zmp_margin")
    summary = ArmSummary(
        trials=len(records),
        falls=falls,
        fall_rate=falls / len(records) if records else math.nan,
        fall_rate_ci95=wilson_interval(falls, len(records)),
        errors=sum(r.error is not None for r in records),
        com_error_median=_median(_values(up, "com_error_max")),
        com_error_worst=max(_values(up, "com_error_max"), default=None),
        zmp_margin_median=_median(worst_margins),
        zmp_margin_worst=min(worst_margins, default=None),
        fall_time_median=_median(_values([r for r in records if r.fell], "fall_time")),
    )
    if reference is None:
        return summary
    theirs = {r.task.trial: r.fell for r in reference}
    pairs = [(theirs[r.task.trial], r.fell) for r in records if r.task.trial in theirs]
    b = sum(ref and not own for ref, own in pairs)
    c = sum(own and not ref for ref, own in pairs)
    p = mcnemar_exact(b, c)
    worse = c > b and p < SIGNIFICANCE
    reference_falls = sum(ref for ref, _ in pairs)
    fewer = len(pairs) == 0 or reference_falls < BAR_THRESHOLD * len(pairs)
    fewer = fewer or sum(own for _, own in pairs) <= BAR_RATIO * reference_falls
    return replace(summary, mcnemar_p=p, discordant=(b, c), worse=worse, bar_met=fewer and not worse)


def _values(records: Iterable[TrialRecord], key: str) -> list[float]:
    """The number ``key`` of each record's summary that has one (a JSON number: int or float)."""
    return [float(v) for r in records if isinstance(v := r.summary.get(key), (int, float))]


def _median(values: Sequence[float]) -> float | None:
    return statistics.median(values) if values else None
