"""Footstep plans, the ZMP reference and swing-foot trajectories of a walk.

A walk starts and ends in double support with the feet side by side: ``start`` seconds standing
still (at least the preview horizon, so that the preview controller starts from rest), then
``duration`` seconds in which the ZMP moves over the left foot. Step i (1..N) swings the foot
opposite to the current stance foot, the right foot first: a single-support phase of
``duration - double_support`` seconds, then a double-support phase of ``double_support``
seconds during which the ZMP moves to the new stance foot. Footprints advance ``length``
metres per step along a path that turns ``turn`` radians per step; the last step closes the
feet side by side. Walking in place is ``length = 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .._validation import non_negative, positive
from ..errors import InvalidParameter

__all__ = ["FootPlan", "Footprint", "GaitParameters", "plan_footsteps", "sample_plan"]

Side = Literal["left", "right"]
SIDES: tuple[Side, Side] = ("left", "right")


@dataclass(frozen=True)
class GaitParameters:
    """What a walk is made of (SI units: m, s, rad)."""

    steps: int = 10
    length: float = 0.05
    """Advance of the footprints per step, m."""
    width: float | None = None
    """Lateral distance between the feet centres, m; None: as in the robot's posture q0."""
    duration: float = 0.5
    """One step, single plus double support, s."""
    double_support: float = 0.1
    """Double-support time within a step, s."""
    clearance: float = 0.03
    """Peak height of the swing sole above the ground, m."""
    turn: float = 0.0
    """Change of heading per step, rad (positive: to the left)."""
    start: float = 1.6
    """Standing still before the walk, s (the ZMP preview horizon)."""
    end: float = 1.5
    """Standing still after the walk while the CoM comes to rest between the feet, s."""

    def __post_init__(self) -> None:
        if not isinstance(self.steps, int) or self.steps < 1:
            raise InvalidParameter(f"steps must be a whole number >= 1, got {self.steps!r}")
        non_negative(self.length, "length")
        positive(self.duration, "duration")
        positive(self.double_support, "double_support")
        if self.double_support >= self.duration:
            raise InvalidParameter(
                f"double_support ({self.double_support} s) must be shorter than the step duration "
                f"({self.duration} s)"
            )
        non_negative(self.clearance, "clearance")
        if not math.isfinite(self.turn) or abs(self.turn) > math.pi / 4:
            raise InvalidParameter(f"turn must be within ±π/4 rad per step, got {self.turn}")
        positive(self.start, "start")
        positive(self.end, "end")
        if self.width is not None:
            positive(self.width, "width")

    @property
    def walk_start(self) -> float:
        """Time of the first lift-off, s."""
        return self.start + self.duration

    @property
    def total_time(self) -> float:
        """Length of the whole walk, s: standing start, the steps, standing end."""
        return self.walk_start + self.steps * self.duration + self.end


class Footprint(NamedTuple):
    """A sole on the ground: centre x, y (m) and heading yaw (rad)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class FootPlan:
    """The footprints of a walk: ``footprints[side][j]`` is the j-th placement of that foot."""

    parameters: GaitParameters
    width: float
    swings: tuple[Side, ...]
    """Which foot swings at step i."""
    footprints: dict[Side, list[Footprint]]


def _lateral(heading: float, offset: float) -> NDArray[np.float64]:
    return offset * np.array([-math.sin(heading), math.cos(heading)])


def plan_footsteps(parameters: GaitParameters, *, left: Footprint, right: Footprint) -> FootPlan:
    """Footprints from the initial feet ``left`` and ``right`` (their midpoint and mean yaw)."""
    width = parameters.width
    if width is None:
        width = math.hypot(left.x - right.x, left.y - right.y)
    heading = 0.5 * (left.yaw + right.yaw)
    centre = np.array([(left.x + right.x) / 2, (left.y + right.y) / 2])
    footprints: dict[Side, list[Footprint]] = {"left": [left], "right": [right]}
    swings: list[Side] = []
    for i in range(1, parameters.steps + 1):
        side: Side = "right" if i % 2 == 1 else "left"
        swings.append(side)
        closing = i == parameters.steps
        if not closing:
            heading += parameters.turn
            centre = centre + parameters.length * np.array([math.cos(heading), math.sin(heading)])
        offset = width / 2 if side == "left" else -width / 2
        x, y = centre + _lateral(heading, offset)
        footprints[side].append(Footprint(float(x), float(y), heading))
    return FootPlan(parameters, width, tuple(swings), footprints)


class PlanSamples(NamedTuple):
    """A foot plan sampled at period T; arrays have N = round(total_time / T) + 1 rows."""

    t: NDArray[np.float64]
    zmp: NDArray[np.float64]
    """(N, 2) ZMP reference, m."""
    feet: dict[Side, NDArray[np.float64]]
    """(N, 4) sole x, y, z, yaw per side."""
    contact: dict[Side, NDArray[np.bool_]]
    """(N,) True while the sole is on the ground."""
    support: NDArray[np.int8]
    """(N,) 0 = left, 1 = right: the stance foot; in double support, the stance foot of the
    single support before (it stays the support until the other foot lifts off)."""


def _smooth(tau: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quintic 0 -> 1 with zero velocity and acceleration at both ends."""
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def sample_plan(plan: FootPlan, T: float) -> PlanSamples:
    """ZMP reference, sole trajectories, contacts and support at period T.

    The ZMP stays at the stance sole's centre in single support and moves linearly between
    centres in double support (from the feet midpoint at the start, back to it at the end).
    A swing sole follows a quintic in x, y and yaw and lifts as 16 h τ² (1 - τ)², which peaks
    at the clearance h and leaves and lands with zero vertical velocity.
    """
    p = plan.parameters
    positive(T, "T")
    n = round(p.total_time / T) + 1
    t = np.arange(n, dtype=np.float64) * T
    sample = np.arange(n)
    at = lambda seconds: round(seconds / T)  # noqa: E731  (phases on whole samples: a partition)
    feet: dict[Side, NDArray[np.float64]] = {side: np.empty((n, 4)) for side in SIDES}
    contact: dict[Side, NDArray[np.bool_]] = {side: np.ones(n, dtype=bool) for side in SIDES}
    support = np.zeros(n, dtype=np.int8)
    zmp = np.empty((n, 2))
    index = {"left": 0, "right": 0}  # current footprint of each foot
    centre = lambda side: np.array(plan.footprints[side][index[side]][:2])  # noqa: E731

    def fill_feet(mask: NDArray[np.bool_]) -> None:
        for side in ("left", "right"):
            x, y, yaw = plan.footprints[side][index[side]]
            feet[side][mask] = [x, y, 0.0, yaw]

    def phase(begin: float, end: float) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
        """Samples in [begin, end) and their progress 0..1 through it."""
        a, b = at(begin), at(end)
        return (sample >= a) & (sample < b), (sample[(sample >= a) & (sample < b)] - a) / (b - a)

    # standing, then the ZMP moves from the midpoint over the first stance foot (left)
    mask = sample < at(p.walk_start)
    fill_feet(mask)
    midpoint = 0.5 * (centre("left") + centre("right"))
    shift, s = phase(p.start, p.walk_start)
    zmp[mask] = midpoint
    zmp[shift] = (1 - s[:, None]) * midpoint + s[:, None] * centre("left")
    single = p.duration - p.double_support
    for i, side in enumerate(plan.swings):
        stance = "left" if side == "right" else "right"
        t0 = p.walk_start + i * p.duration
        # single support on `stance`, `side` swings
        mask, tau = phase(t0, t0 + single)
        fill_feet(mask)
        support[mask] = 0 if stance == "left" else 1
        zmp[mask] = centre(stance)
        contact[side][mask] = False
        start, goal = plan.footprints[side][index[side]], plan.footprints[side][index[side] + 1]
        blend = _smooth(tau)[:, None]
        feet[side][mask, 0:2] = (1 - blend) * np.array(start[:2]) + blend * np.array(goal[:2])
        feet[side][mask, 2] = 16.0 * p.clearance * tau**2 * (1 - tau) ** 2
        feet[side][mask, 3] = (1 - blend[:, 0]) * start.yaw + blend[:, 0] * goal.yaw
        index[side] += 1
        # double support: the ZMP moves to the new stance foot, which is `side`
        mask, s = phase(t0 + single, t0 + p.duration)
        fill_feet(mask)
        support[mask] = 0 if stance == "left" else 1
        target = centre(side) if i + 1 < len(plan.swings) else 0.5 * (centre("left") + centre("right"))
        zmp[mask] = (1 - s[:, None]) * centre(stance) + s[:, None] * target
    # final double support at the midpoint
    mask = sample >= at(p.walk_start + p.steps * p.duration)
    fill_feet(mask)
    support[mask] = 0 if plan.swings[-1] == "right" else 1  # the last stance foot
    zmp[mask] = 0.5 * (centre("left") + centre("right"))
    return PlanSamples(t, zmp, feet, contact, support)
