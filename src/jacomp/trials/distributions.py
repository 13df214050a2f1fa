"""Distributions of the error levels: a fixed value, or a seeded draw.

In a campaign file a quantity is a plain value (``0.1``, ``"up"``) or a one-key table naming
its distribution: ``{uniform = [low, high]}``, ``{normal = [mean, std]}``,
``{choice = [a, b, ...]}`` (equally likely) or ``{integers = [low, high]}`` (whole numbers,
both ends included).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ._toml import Table, is_number

__all__ = [
    "DISTRIBUTIONS",
    "Choice",
    "Distribution",
    "Fixed",
    "Integers",
    "Normal",
    "Uniform",
    "parse_quantity",
]

Kind = Literal["number", "integer", "text"]
DISTRIBUTIONS: dict[Kind, tuple[str, ...]] = {
    "number": ("uniform", "normal", "choice"),
    "integer": ("integers", "choice"),
    "text": ("choice",),
}
"""The distributions each kind of quantity accepts, besides a plain value."""


@dataclass(frozen=True)
class Fixed:
    """The same value in every trial."""

    value: float | int | str

    def draw(self, rng: np.random.Generator, size: int | None = None) -> float | int | str | NDArray:
        """One value (``size`` None) or ``size`` values drawn with ``rng``."""
        return self.value if size is None else np.full(size, self.value)

    @property
    def bounds(self) -> tuple[float, float]:
        """The smallest and largest value a draw can take (-inf, inf when unbounded or not numbers)."""
        return (self.value, self.value) if is_number(self.value) else (-math.inf, math.inf)


@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high]."""

    low: float
    high: float

    def draw(self, rng: np.random.Generator, size: int | None = None) -> float | NDArray:
        """One value (``size`` None) or ``size`` values drawn with ``rng``."""
        value = rng.uniform(self.low, self.high, size)
        return float(value) if size is None else value

    @property
    def bounds(self) -> tuple[float, float]:
        """The smallest and largest value a draw can take (-inf, inf when unbounded or not numbers)."""
        return (self.low, self.high)


@dataclass(frozen=True)
class Normal:
    """Gaussian with ``mean`` and standard deviation ``std`` (unbounded)."""

    mean: float
    std: float

    def draw(self, rng: np.random.Generator, size: int | None = None) -> float | NDArray:
        """One value (``size`` None) or ``size`` values drawn with ``rng``."""
        value = rng.normal(self.mean, self.std, size)
        return float(value) if size is None else value

    @property
    def bounds(self) -> tuple[float, float]:
        """The smallest and largest value a draw can take (-inf, inf when unbounded or not numbers)."""
        return (self.mean, self.mean) if self.std == 0 else (-math.inf, math.inf)


@dataclass(frozen=True)
class Integers:
    """A whole number in [low, high], both included, equally likely."""

    low: int
    high: int

    def draw(self, rng: np.random.Generator, size: int | None = None) -> int | NDArray:
        """One value (``size`` None) or ``size`` values drawn with ``rng``."""
        value = rng.integers(self.low, self.high, size, endpoint=True)
        return int(value) if size is None else value

    @property
    def bounds(self) -> tuple[float, float]:
        """The smallest and largest value a draw can take (-inf, inf when unbounded or not numbers)."""
        return (self.low, self.high)


@dataclass(frozen=True)
class Choice:
    """One of ``options``, equally likely."""

    options: tuple[float | int | str, ...]

    def draw(self, rng: np.random.Generator, size: int | None = None) -> float | int | str | NDArray:
        """One value (``size`` None) or ``size`` values drawn with ``rng``."""
        picks = rng.integers(0, len(self.options), size)
        if size is None:
            return self.options[int(picks)]
        return np.array(self.options)[picks]

    @property
    def bounds(self) -> tuple[float, float]:
        """The smallest and largest value a draw can take (-inf, inf when unbounded or not numbers)."""
        numbers = [o for o in self.options if is_number(o)]
        if len(numbers) == len(self.options):
            return (min(numbers), max(numbers))
        return (-math.inf, math.inf)


Distribution = Fixed | Uniform | Normal | Integers | Choice
"""A seeded distribution of one quantity of an error level (docs/trials.md)."""


def parse_quantity(
    table: Table,
    key: str,
    *,
    kind: Kind = "number",
    minimum: float | None = None,
    above: float | None = None,
    choices: tuple[str, ...] | None = None,
) -> Distribution:
    """The quantity ``table[key]``: its distribution, checked to stay within its domain.

    ``minimum``/``above`` bound numbers (an unbounded distribution is refused for a bounded
    quantity); ``choices`` are the valid texts.
    """
    value = table.value(key)
    if isinstance(value, dict):
        return _checked(_parse_distribution(table, key, value, kind), table, key, minimum, above, choices)
    plain = {
        "number": is_number(value) and math.isfinite(value),
        "integer": isinstance(value, int) and not isinstance(value, bool),
        "text": isinstance(value, str),
    }[kind]
    if not plain:
        valid = " or ".join(f"{{{d} = ...}}" for d in DISTRIBUTIONS[kind])
        raise table.error(key, f"expected a {kind} or a distribution ({valid}), got {value!r}")
    fixed = Fixed(float(value) if kind == "number" else value)
    return _checked(fixed, table, key, minimum, above, choices)


def _parse_distribution(table: Table, key: str, value: dict, kind: Kind) -> Distribution:
    valid = DISTRIBUTIONS[kind]
    if len(value) != 1 or next(iter(value)) not in valid:
        name = ", ".join(map(repr, value)) or "none"
        raise table.error(
            key, f"unknown distribution {name}; valid for a {kind}: {', '.join(valid)} (or a plain value)"
        )
    name, arguments = next(iter(value.items()))
    if name == "choice":
        ok = {
            "number": lambda o: is_number(o) and math.isfinite(o),
            "integer": lambda o: isinstance(o, int) and not isinstance(o, bool),
            "text": lambda o: isinstance(o, str),
        }[kind]
        if not isinstance(arguments, list) or not arguments or not all(ok(o) for o in arguments):
            raise table.error(key, f"choice: expected a non-empty list of {kind}s, got {arguments!r}")
        return Choice(tuple(float(o) if kind == "number" else o for o in arguments))
    pair = Table({name: arguments}, path=table.path, key=table.where(key))
    if name == "integers":
        pair_of_ints = (
            isinstance(arguments, list)
            and len(arguments) == 2
            and all(isinstance(a, int) and not isinstance(a, bool) for a in arguments)
        )
        if not pair_of_ints:
            raise pair.error(name, f"expected [low, high], two whole numbers, got {arguments!r}")
        low, high = arguments
        if low > high:
            raise pair.error(name, f"low {low} is above high {high}")
        return Integers(low, high)
    first, second = pair.numbers(name, 2)
    if name == "uniform":
        if first > second:
            raise pair.error(name, f"low {first:g} is above high {second:g}")
        return Uniform(first, second)
    if second < 0:
        raise pair.error(name, f"the standard deviation must be >= 0, got {second:g}")
    return Normal(first, second)


def _checked(
    distribution: Distribution,
    table: Table,
    key: str,
    minimum: float | None,
    above: float | None,
    choices: tuple[str, ...] | None,
) -> Distribution:
    if choices is not None:
        if isinstance(distribution, Choice):
            options = distribution.options
        elif isinstance(distribution, Fixed):
            options = (distribution.value,)
        else:  # a number's distribution for a quantity of named values
            raise table.error(key, f"expected one of {', '.join(choices)}, got {_describe(distribution)}")
        for option in options:
            if option not in choices:
                raise table.error(key, f"unknown value {option!r}; valid: {', '.join(choices)}")
        return distribution
    low, _ = distribution.bounds
    if minimum is not None and not low >= minimum:
        raise table.error(key, f"must stay >= {minimum:g} (got {_describe(distribution)})")
    if above is not None and not low > above:
        raise table.error(key, f"must stay > {above:g} (got {_describe(distribution)})")
    return distribution


def _describe(distribution: Distribution) -> str:
    if isinstance(distribution, Normal):
        return f"normal [{distribution.mean:g}, {distribution.std:g}], which is unbounded; use uniform"
    if isinstance(distribution, Fixed):
        return repr(distribution.value)
    low, high = distribution.bounds
    return f"values from {low:g} to {high:g}"
