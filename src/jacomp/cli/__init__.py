"""The ``jacomp`` command line: one module per group of commands, each a parser function and a
command function (``scara``, ``robots``, ``trajectories``, ``play``, ``analysis``, ``trials``)."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Callable, Sequence

from .. import __version__
from ..errors import JacompError
from ._common import UsageError, _Commands, _Parser
from ._files import _refuse_overwriting_inputs
from .analysis import _parser_analyze, _parser_stability
from .play import _parser_application, _parser_onset, _parser_play
from .robots import _parser_robots
from .scara import _parser_demo, _parser_scara
from .trajectories import _parser_check, _parser_db, _parser_gait
from .trials import _parser_trials

_PARSERS: tuple[Callable[[_Commands], None], ...] = (
    _parser_demo,
    _parser_scara,
    _parser_robots,
    _parser_gait,
    _parser_check,
    _parser_play,
    _parser_application,
    _parser_onset,
    _parser_analyze,
    _parser_stability,
    _parser_trials,
    _parser_db,
)
"""The subcommands, in the order of ``jacomp --help``."""


def build_parser() -> argparse.ArgumentParser:
    """The ``jacomp`` command line: one subcommand per `_PARSERS` entry."""
    parser = _Parser(prog="jacomp", description="Jacobi Compensation of precalculated humanoid trajectories.")
    parser.add_argument("--version", action="version", version=f"jacomp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in _PARSERS:
        add(sub)
    return parser


class Terminated(Exception):
    """SIGTERM, raised in the main thread so that outputs being written are left whole."""


def _terminate(signum: int, frame: object) -> None:
    raise Terminated


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``jacomp`` with ``argv`` (default: the process's arguments); returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    previous = (
        signal.signal(signal.SIGTERM, _terminate)
        if threading.current_thread() is threading.main_thread()
        else None
    )
    try:  # Ctrl-C and SIGTERM from the start (the parser imports most of jacomp)
        try:
            # argparse turns "--option=--" into an empty list without calling the option's type
            if quirk := next((a for a in argv if a.startswith("-") and a.endswith("=--")), None):
                raise UsageError(f"jacomp: {quirk}: '--' is not a value")
            args = build_parser().parse_args(argv)
        except UsageError as exc:
            print(f"jacomp: error: {exc}", file=sys.stderr)
            return 2
        _refuse_overwriting_inputs(args)
        return args.func(args)
    except KeyboardInterrupt:
        print("\njacomp: interrupted; files being written were left as they were", file=sys.stderr)
        return 130
    except Terminated:
        print("\njacomp: terminated; files being written were left as they were", file=sys.stderr)
        return 143
    except JacompError as exc:
        print(f"jacomp: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        where = exc.filename2 or exc.filename or ""  # os.replace: the target, not the temporary file
        print(f"jacomp: error: {exc.strerror or exc}: {where}".rstrip(": "), file=sys.stderr)
        return 2
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
