"""``jacomp robots``: the built-in robot descriptions."""

from __future__ import annotations

import argparse
from dataclasses import fields

from ..errors import JacompError
from ..models.robot import Robot
from ._common import _Commands


def _cmd_robots(args: argparse.Namespace) -> int:
    from ..models import builtin_robots, load_robot

    for name in builtin_robots():
        try:
            robot = load_robot(name)
        except JacompError as exc:
            print(f"{name:<10} unavailable: {exc}")
            continue
        base = "floating base" if robot.floating_base else "fixed base"
        roles = ", ".join(f"{k}={v}" for k, v in robot.frames.items())
        print(f"{name:<10} {robot.n_joints:>2} joints, {base}; frames: {roles}{_walking(robot)}")
    return 0


LOOPS = (
    ("attitude_gain", "body attitude K_A", "1/s"),
    ("landing_gain", "landing attitude K_L", "1/s"),
    ("foot_damping", "foot damping D", "N m s/rad"),
)
"""The optional loops of the walking compensator (`jacomp.walking.FeedbackGains`, 0: off)."""


def _walking(robot: Robot) -> str:
    """The walking compensator's defaults of a biped (its law, the optional loops its description
    turns on, and its step adjustment), or ""."""
    if not robot.floating_base or robot.sole_size is None:
        return ""
    from ..walking import FeedbackGains, StepAdjustment, default_feedback
    from ..walking.stepping import default_stepping

    gains = FeedbackGains.for_robot(robot)
    values = {name: getattr(gains, name) for name, _, _ in LOOPS}
    loops = [f"{label} {values[name]:g} {unit}" for name, label, unit in LOOPS if values[name] > 0.0]

    stepping = default_stepping(robot)
    if stepping is None:
        steps = "no step adjustment"
    else:
        default = StepAdjustment()
        changed = [
            f"{f.name} = {getattr(stepping, f.name):g}"
            for f in fields(StepAdjustment)
            if getattr(stepping, f.name) != getattr(default, f.name)
        ]
        steps = "step adjustment" + (f" ({', '.join(changed)})" if changed else "")
    return f"; walking: {', '.join([f'{default_feedback(robot)} law', *loops, steps])}"


def _parser_robots(sub: _Commands) -> None:
    """The ``jacomp robots`` subcommand."""
    robots = sub.add_parser("robots", help="list the built-in robot descriptions")
    robots.set_defaults(func=_cmd_robots)
