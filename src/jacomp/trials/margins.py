"""Robustness margins: the largest disturbance each controller survives, per seed.

For each seed (a plant drawn from the margins' errors, the same for every controller) the
size of one disturbance (payload fraction, slope angle or push Δv) is searched on [low, high]
in one of two ways (``search``):

- ``"bisection"`` (the default): first ``high`` (surviving it ends the search: the margin is at
  least ``high``), then ``low`` (falling there too ends it: the robot survived no size of the
  range, and its margin is 0, below the range), then ``iterations`` halvings of the bracket. The
  margin is the largest size seen to survive. It finds one transition in the bracket, and so
  assumes that survival is monotone in the size: a controller that survives 0.5 and falls at 0.4
  gets 0.5.
- ``"sweep"``: ``low``, ``low + step``, ... up to ``high``, until the first fall; the margin is the
  size before it (0 if ``low`` falls, ``high`` if nothing does): the largest size below which
  every size of the grid is survived. It costs a trial per grid size up to the margin.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal, NamedTuple, get_args

from .levels import Disturbance, ErrorLevel

__all__ = [
    "DEFAULT_ITERATIONS",
    "SEARCHES",
    "UNITS",
    "MarginSearch",
    "MarginSummary",
    "Margins",
    "Search",
    "bisect",
    "summarise_margins",
    "survival",
    "sweep",
]

DEFAULT_ITERATIONS = 4
"""Halvings of the bracket after its two ends: the margin to (high - low) / 16."""

Search = Literal["bisection", "sweep"]
"""How a margin is searched (see the module)."""
SEARCHES: tuple[Search, ...] = get_args(Search)
"""Every `Search`."""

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
    search: Search = "bisection"
    step: float | None = None
    """The sweep's step (None: see `sweep_step`)."""

    @property
    def sweep_step(self) -> float:
        """The sweep's step: ``step``, or the bisection's resolution (high - low) / 2^iterations."""
        return self.step if self.step is not None else (self.high - self.low) / 2**self.iterations

    @property
    def grid(self) -> tuple[float, ...]:
        """The sizes a sweep tries, in order: low, low + step, ... up to high."""
        count = math.floor((self.high - self.low) / self.sweep_step + 1e-9)
        # rounded, so that 0.1 + 2 * 0.1 is the 0.3 a reader wrote (12 digits: far below any step)
        return tuple(round(self.low + i * self.sweep_step, 12) for i in range(count + 1))

    @property
    def evaluations(self) -> int:
        """Most trials the search of one seed and controller takes."""
        return 2 + self.iterations if self.search == "bisection" else len(self.grid)

    def advance(self, falls: Sequence[bool]) -> MarginSearch:
        """The search replayed from the outcomes of its trials so far (True: the robot fell)."""
        return bisect(self, falls) if self.search == "bisection" else sweep(self, falls)

    def describe(self) -> str:
        """The search in words, for reports."""
        if self.search == "bisection":
            halvings = f"{self.iterations} halvings after the two ends"
            return f"bisection on [{self.low:g}, {self.high:g}] ({halvings})"
        sizes = f"[{self.low:g}, {self.grid[-1]:g}] in steps of {self.sweep_step:g}"
        return f"a sweep up {sizes}, to the size before the first fall"

    def level(self, size: float) -> ErrorLevel:
        """The errors with the disturbance's size set."""
        return self.errors.with_size(self.disturbance, size)


class MarginSearch(NamedTuple):
    """Where the search of one margin stands after some trials."""

    next_size: float | None
    """The size to try next (None: finished)."""
    margin: float | None
    """Largest size survived (None until finished)."""


def bisect(margins: Margins, falls: Sequence[bool]) -> MarginSearch:
    """Replay a bisection from the outcomes of its trials so far (True: the robot fell)."""
    if not falls:
        return MarginSearch(margins.high, None)
    if not falls[0]:
        return MarginSearch(None, margins.high)
    if len(falls) == 1:
        return MarginSearch(margins.low, None)
    if falls[1]:
        return MarginSearch(None, 0.0)  # no size of the range survived
    low, high = margins.low, margins.high
    for k in range(margins.iterations):
        middle = 0.5 * (low + high)
        if len(falls) == 2 + k:
            return MarginSearch(middle, None)
        low, high = (middle, high) if not falls[2 + k] else (low, middle)
    return MarginSearch(None, low)


def sweep(margins: Margins, falls: Sequence[bool]) -> MarginSearch:
    """Replay a sweep up the grid from the outcomes of its trials so far (True: the robot fell)."""
    grid = margins.grid
    if falls and falls[-1]:  # the first fall ends it
        return MarginSearch(None, grid[len(falls) - 2] if len(falls) > 1 else 0.0)
    if len(falls) == len(grid):
        return MarginSearch(None, grid[-1])
    return MarginSearch(grid[len(falls)], None)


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
