"""``jacomp robots``: the built-in robot descriptions."""

from __future__ import annotations

import argparse

from ..errors import JacompError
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
        print(f"{name:<10} {robot.n_joints:>2} joints, {base}; frames: {roles}")
    return 0


def _parser_robots(sub: _Commands) -> None:
    """The ``jacomp robots`` subcommand."""
    robots = sub.add_parser("robots", help="list the built-in robot descriptions")
    robots.set_defaults(func=_cmd_robots)
