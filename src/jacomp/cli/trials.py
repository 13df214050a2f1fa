"""``jacomp trials``: a robustness campaign on Dask (docs/trials.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._common import _Commands, _number


def _cmd_trials(args: argparse.Namespace) -> int:
    from ..trials import run_campaign
    from ..trials.progress import ProgressLine
    from ..trials.report import text_table

    try:
        run = run_campaign(
            args.config,
            args.output,
            scheduler=args.scheduler,
            workers=args.workers,
            serial=args.serial,
            on_progress=ProgressLine(),
        )
    except KeyboardInterrupt:
        print(f"\njacomp: interrupted; the same command resumes into {args.output}", file=sys.stderr)
        return 130
    print("\n".join(text_table(run.summary)))
    print(f"{run.ran} trials run in {run.wall:.1f} s, {run.reused} read from {run.files['trials']}")
    for name in ("summary", "report"):
        print(run.files[name])
    return 0


def _parser_trials(sub: _Commands) -> None:
    """The ``jacomp trials`` subcommand."""
    trials = sub.add_parser(
        "trials", help="a robustness campaign: paired trials of seeded plant errors, on Dask (docs/trials.md)"
    )
    trials.add_argument("config", type=Path, help="campaign file (.toml)")
    trials.add_argument("-o", "--output", type=Path, required=True, help="folder of results (resumable)")
    trials.add_argument("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")
    trials.add_argument(
        "--workers",
        type=_number(1, 256, integer=True),
        help="worker processes of the local cluster (default: one per core)",
    )
    trials.add_argument("--serial", action="store_true", help="run every trial in this process, without Dask")
    trials.set_defaults(func=_cmd_trials)
