"""What the commands share: the progress bar, option types with their ranges, the parser that
refuses in one line, the gain options and the summaries printed by several commands."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from ..errors import InvalidParameter

if TYPE_CHECKING:  # the commands import what they use when they run: a quick --help
    from ..sim.playback import Playback


DEFAULT_OUT = Path("jacomp-out")


MAX_SAMPLES = 200_000
"""Most samples a command resamples a trajectory to: 800 s at the paper's 4 ms; a million
samples of Jacobians take hours and gigabytes, so a shorter period is a typo."""


class Progress:
    """A one-line progress bar on stderr: ``progress(k, n)``."""

    def __init__(self, label: str, width: int = 30) -> None:
        self.label, self.width, self._shown = label, width, -1

    def __call__(self, k: int, n: int) -> None:
        percent = 100 * k // max(n, 1)
        if percent == self._shown:
            return
        self._shown = percent
        if not sys.stderr.isatty():  # logs: a line at each quarter instead of a redrawn bar
            if percent % 25 == 0:
                print(f"{self.label}: {percent}%", file=sys.stderr, flush=True)
            return
        filled = self.width * k // max(n, 1)
        end = "\n" if k >= n else ""
        bar = "#" * filled + "-" * (self.width - filled)
        print(f"\r{self.label} [{bar}] {percent:3d}%", end=end, file=sys.stderr, flush=True)


def _number(
    low: float = -math.inf, high: float = math.inf, *, open_low: bool = False, integer: bool = False
) -> Callable[[str], float | int]:
    """An argparse type: a finite number in [low, high] ((low, high] with ``open_low``), so that
    a bad option is refused with its valid range before anything runs."""

    def parse(text: str) -> float | int:
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected {'a whole' if integer else 'a'} number, got {text!r}"
            ) from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
        below = value <= low if open_low else value < low
        if below or value > high:
            left = "(" if open_low else "["
            raise argparse.ArgumentTypeError(f"{text} is outside its valid range {left}{low:g}, {high:g}]")
        return value

    return parse


FRACTION = _number(0.0, 1.0)


def _floats(text: str, name: str, *, low: float = -math.inf, high: float = math.inf) -> list[float]:
    """Comma-separated finite numbers in [low, high]."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidParameter(f"{name}: expected comma-separated numbers, got {text!r}") from None
    bad = [v for v in values if not (math.isfinite(v) and low <= v <= high)]
    if bad:
        raise InvalidParameter(f"{name}: {bad[0]:g} is outside its valid range [{low:g}, {high:g}]")
    return values


def _run_name(args: argparse.Namespace) -> str:
    """The command line of this run, for the manifest of its output folder."""
    return "jacomp " + " ".join(sys.argv[1:]) if sys.argv[1:] else f"jacomp {args.command}"


def _zmp_summary(result: Playback) -> str:
    worst = (
        "none: a sample had no sole on the ground"
        if result.worst_zmp_margin == -math.inf
        else f"{result.worst_zmp_margin * 1e3:.1f} mm"
    )
    return (
        f"simulated ZMP (contact forces): worst margin {worst}, "
        f"median {result.median_zmp_margin * 1e3:.1f} mm, "
        f"on a sole edge {100 * result.edge_fraction:.0f} % of the time"
    )


def _add_gains(
    parser: argparse.ArgumentParser, *, gain_p: float | None, gain_d: float | None, help_p: str, help_d: str
) -> None:
    """``--gain-p`` (Γ_P, 1/s) and ``--gain-d`` (Γ_D), as the tasks name them; ``--gamma-p`` and
    ``--gamma-d``, their former names, stay as hidden aliases."""
    p_type, d_type = _number(0.0, 1e4, open_low=True), _number(0.0, 1e3)
    parser.add_argument("--gain-p", type=p_type, default=gain_p, help=f"Γ_P in 1/s (default: {help_p})")
    parser.add_argument("--gain-d", type=d_type, default=gain_d, help=f"Γ_D (default: {help_d})")
    parser.add_argument("--gamma-p", dest="gain_p", type=p_type, default=gain_p, help=argparse.SUPPRESS)
    parser.add_argument("--gamma-d", dest="gain_d", type=d_type, default=gain_d, help=argparse.SUPPRESS)


class UsageError(Exception):
    """A command line argparse refuses (unknown option, bad value): one line, exit code 2."""


class _NegativeNumber:
    """What argparse takes for a negative number rather than an option: anything ``float``
    reads (``-5e-2``, ``-inf``, ``-nan``), not only argparse's ``-1`` and ``-.5``, so that
    ``--kp -inf`` reaches the option's validator and is refused with its range."""

    @staticmethod
    def match(text: str) -> bool:
        try:
            float(text)
        except ValueError:
            return False
        return text.startswith("-")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``jacomp: error: ...``) instead of usage and exit."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NegativeNumber()  # type: ignore[assignment]

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


_Commands = argparse._SubParsersAction
"""What `build_parser` adds the subcommands to."""
