"""Safe gains for a floating-base robot, measured before a real robot falls.

The linear certificate of `jacomp.analysis.stability` covers fixed bases only: the contact
with the ground is not in its model. For a walking robot the onset is measured instead, by
bisection in simulation: a gain value is *safe* when none of ``seeds`` nominal walks (the
robot's plant with its link masses drawn within ±``spread``) falls; the result is the largest
safe value found. The robot descriptions keep it as ``[walking] safe_<gain>``, and a walking
compensator built with a gain above it warns (`jacomp.walking.GainWarning`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .._validation import positive
from ..errors import InvalidParameter
from ..models.robot import Robot
from ..sim import JointPD, ModelErrors, MujocoPlant
from ..sim.playback import play
from ..trajectory.files import Trajectory
from .compensator import WalkingCompensator
from .feedback import Feedback, FeedbackGains

__all__ = ["DEFAULT_BISECTION_STEPS", "DEFAULT_SEEDS", "Onset", "gain_onset"]

DEFAULT_SEEDS = 4
"""Nominal walks (seeds of the initial posture's spread) tried at each gain value."""

DEFAULT_BISECTION_STEPS = 5
"""Bisection steps of `gain_onset`: the onset to 1/32 of the search interval."""


class Onset(NamedTuple):
    """The result of `gain_onset`."""

    gain: str
    safe: float
    """Largest value at which no nominal walk fell."""
    unsafe: float | None
    """Smallest value at which one fell (None if even the upper bound was safe)."""
    tested: tuple[tuple[float, int, int], ...]
    """(value, falls, walks) for every value tried, in order (a value stops at its first fall)."""


def gain_onset(
    robot: Robot,
    trajectory: Trajectory,
    *,
    gain: str,
    upper: float,
    feedback: Feedback | None = None,
    seeds: int = DEFAULT_SEEDS,
    spread: float = 0.05,
    iterations: int = DEFAULT_BISECTION_STEPS,
    on_walk: Callable[[float, int, bool], None] | None = None,
) -> Onset:
    """Bisect ``gain`` (a `FeedbackGains` field) on [0, upper] for the largest safe value."""
    names = [f.name for f in dataclasses.fields(FeedbackGains)]
    if gain not in names:
        raise InvalidParameter(f"unknown gain {gain!r}; valid: {', '.join(names)}")
    positive(upper, "upper bound")
    if seeds < 1 or iterations < 1:
        raise InvalidParameter(f"seeds and iterations must be >= 1, got {seeds} and {iterations}")
    base = FeedbackGains.for_robot(robot)
    bodies = _bodies(robot)
    tested: list[tuple[float, int, int]] = []

    def falls(value: float) -> int:
        gains = dataclasses.replace(base, **{gain: value})
        count, walked = 0, 0
        for seed in range(seeds):
            rng = np.random.default_rng(seed)
            scale = {b: float(rng.uniform(1 - spread, 1 + spread)) for b in bodies}
            plant = MujocoPlant(robot, errors=ModelErrors(mass_scale=scale))
            walker = WalkingCompensator(robot, trajectory, feedback=feedback, gains=gains)
            fell = play(robot, trajectory, JointPD(robot), plant=plant, walker=walker).fell
            count += fell
            walked += 1
            if on_walk is not None:
                on_walk(value, seed, fell)
            if fell:
                break  # one fall is enough to call the value unsafe
        tested.append((value, count, walked))
        return count

    if not falls(upper):
        return Onset(gain, upper, None, tuple(tested))
    safe, unsafe = 0.0, upper
    for _ in range(iterations):
        middle = 0.5 * (safe + unsafe)
        if falls(middle):
            unsafe = middle
        else:
            safe = middle
    return Onset(gain, safe, unsafe, tuple(tested))


def _bodies(robot: Robot) -> list[str]:
    model = MujocoPlant(robot).model
    return [model.body(i).name for i in range(1, model.nbody)]
