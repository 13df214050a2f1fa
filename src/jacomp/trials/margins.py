"""Robustness margins: the largest disturbance each controller survives, by bisection per seed.

For each seed (a plant drawn from the margins' errors, the same for every controller) the
size of one disturbance (payload fraction, slope angle or push Δv) is bisected on
[low, high]: first ``high`` (surviving it ends the search: the margin is at least ``high``),
then ``low`` (falling there too ends it: the robot survived no size of the range, and its margin
is 0, below the range), then ``iterations`` halvings of the bracket. The margin is the largest
size seen to survive. Survival need not be monotone
in the size; bisection finds one transition in the bracket.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

from .levels import Disturbance, ErrorLevel

__all__ = [
    "DEFAULT_ITERATIONS",
    "UNITS",
    "Bisection",
    "MarginSummary",
    "Margins",
    "bisect",
    "summarise_margins",
    "survival",
]

DEFAULT_ITERATIONS = 4
"""Halvings of the bracket after its two ends: the margin to (high - low) / 16."""

UNITS: dict[str, str] = {"payload": "fraction of the total mass", "slope": "degrees", "push": "Δv, m/s"}
"""Unit of each disturbance's size, for reports."""


@dataclass(frozen=True)
class Margins:
    """The ``[margins]`` section of a campaign."""

    disturbance: Disturbance
    low: float
    high: float
    seeds: int
    iterations: int
    errors: ErrorLevel
    """The plant of each seed; the disturbance's size is left open."""

    @property
    def evaluations(self) -> int:
        """Most trials one bisection takes."""
        return 2 + self.iterations

    def level(self, size: float) -> ErrorLevel:
        """The errors with the disturbance's size set."""
        return self.errors.with_size(self.disturbance, size)


class Bisection(NamedTuple):
    """Where a bisection stands after some trials."""

    next_size: float | None
    """The size to try next (None: finished)."""
    margin: float | None
    """Largest size survived (None until finished)."""


def bisect(margins: Margins, falls: Sequence[bool]) -> Bisection:
    """Replay a bisection from the outcomes of its trials so far (True: the robot fell)."""
    if not falls:
        return Bisection(margins.high, None)
    if not falls[0]:
        return Bisection(None, margins.high)
    if len(falls) == 1:
        return Bisection(margins.low, None)
    if falls[1]:
        return Bisection(None, 0.0)  # no size of the range survived
    low, high = margins.low, margins.high
    for k in range(margins.iterations):
        middle = 0.5 * (low + high)
        if len(falls) == 2 + k:
            return Bisection(middle, None)
        low, high = (middle, high) if not falls[2 + k] else (low, middle)
    return Bisection(None, low)


class MarginSummary(NamedTuple):
    """One controller's margins over the seeds."""

    margins: tuple[float, ...]
    """Per seed, in seed order (finished bisections only)."""
    median: float | None
    ratio_median: float | None
    """Median over the seeds of this margin / the reference controller's (seeds where the
    reference's margin is above 0); None for the reference or without such seeds."""
    ratio_seeds: int


def summarise_margins(
    results: Mapping[str, Mapping[int, float]], *, reference: str | None
) -> dict[str, MarginSummary]:
    """``results[controller][seed]`` margins → per-controller summaries (ratios to ``reference``)."""
    summaries = {}
    base = results.get(reference, {}) if reference is not None else {}
    for controller, by_seed in results.items():
        values = tuple(by_seed[s] for s in sorted(by_seed))
        ratios = (
            [] if controller == reference else [v / base[s] for s, v in by_seed.items() if base.get(s, 0) > 0]
        )
        summaries[controller] = MarginSummary(
            margins=values,
            median=statistics.median(values) if values else None,
            ratio_median=statistics.median(ratios) if ratios else None,
            ratio_seeds=len(ratios),
        )
    return summaries


def survival(values: Sequence[float], sizes: Iterable[float]) -> list[float]:
    """Fraction of the seeds whose margin is at least each of ``sizes``."""
    n = len(values)
    return [sum(v >= s for v in values) / n if n else math.nan for s in sizes]
