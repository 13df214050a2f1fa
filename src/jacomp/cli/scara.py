"""``jacomp scara`` and ``jacomp demo``: the Scara experiments of Sec. III (and the demo's walk)."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, cast, get_args

from ..atomic import staged_folder
from ._common import DEFAULT_OUT, Progress, _add_gains, _Commands, _number, _run_name, _zmp_summary
from .play import _application

if TYPE_CHECKING:  # the commands import what they use when they run: a quick --help
    from ..experiments.scara import Experiment, ScaraSettings


def _scara_settings(args: argparse.Namespace) -> ScaraSettings:
    from ..experiments.scara import ScaraSettings

    defaults = ScaraSettings()
    return ScaraSettings(
        K_P=args.kp if args.kp is not None else defaults.K_P,
        K_D=args.kd if args.kd is not None else defaults.K_D,
        gain_p=args.gain_p if args.gain_p is not None else defaults.gain_p,
        gain_d=args.gain_d if args.gain_d is not None else defaults.gain_d,
        T=args.T if args.T is not None else defaults.T,
        k=args.k if args.k is not None else defaults.k,
        duration=args.duration if args.duration is not None else defaults.duration,
        plane=args.plane,
        mass_scale=args.mass_scale,
        limiter=args.limiter,
    )


def _run_scara(experiments: Sequence[Experiment], args: argparse.Namespace) -> int:
    from ..experiments.scara import plot_experiment, run_experiment

    settings = _scara_settings(args)
    out: Path = args.output
    for experiment in experiments:
        result = run_experiment(experiment, settings)
        with staged_folder(out, run=_run_name(args)) as stage:  # the CSV and the PNG together
            result.log.write_csv(stage / f"{experiment}.csv")
            plot_experiment(result, stage / f"{experiment}.png")
        csv_path, png_path = out / f"{experiment}.csv", out / f"{experiment}.png"
        print(
            f"{experiment:<20} settled to 1 mm at {result.settling_time:.2f} s, "
            f"final error {result.task_error[-1] * 1e3:.3f} mm, "
            f"foot drift max {result.foot_drift.max() * 1e3:.1f} mm, "
            f"end {result.foot_drift[-1] * 1e3:.2f} mm"
        )
        print(f"{'':<20} {csv_path}\n{'':<20} {png_path}")
    return 0


def _cmd_scara(args: argparse.Namespace) -> int:
    return _run_scara([cast("Experiment", args.experiment)], args)


def _cmd_demo(args: argparse.Namespace) -> int:
    from ..experiments.scara import EXPERIMENTS

    print(f"jacomp demo: the three Scara experiments of Sec. III into {args.output}/")
    _run_scara(EXPERIMENTS, args)
    print("\nand a precalculated walk of the 17-DoF humanoid biped17, replayed in MuJoCo:")
    code = _demo_walk(args.output)
    print("\nand Sec. III's 'move swing leg outwards' on that robot, walking (jacomp application swing-out):")
    return max(code, _application("swing-out", args.output))


def _demo_walk(out: Path) -> int:
    from ..experiments.demo import demo_walk

    walk = demo_walk(out, progress=Progress)
    if walk.no_animation is not None:
        print(f"jacomp: no animation: {walk.no_animation}", file=sys.stderr)
    report, result = walk.check, walk.playback
    base_x = math.nan if result.base_final is None else result.base_final[0]  # biped17: a floating base
    print(
        f"{'biped17 walk':<20} check {'passed' if report.passed else 'FAILED'}: multibody ZMP margin "
        f"{report.zmp_margin * 1e3:.1f} mm; playback {'FELL' if result.fell else 'stayed up'}, base at "
        f"x = {base_x:.3f} m;\n{'':<20} {_zmp_summary(result)}"
    )
    for path in walk.files:
        print(f"{'':<20} {path}")
    return 0 if walk.passed else 1


def _add_scara_options(parser: argparse.ArgumentParser) -> None:
    from ..experiments.scara import Plane, ScaraSettings

    d = ScaraSettings()
    parser.add_argument(
        "-o", "--output", type=Path, default=DEFAULT_OUT, help="output folder (default: %(default)s)"
    )
    parser.add_argument(
        "--plane",
        choices=get_args(Plane),
        default=d.plane,
        help="plane of motion; vertical puts gravity in the plane (default: %(default)s)",
    )
    _add_gains(parser, gain_p=None, gain_d=None, help_p=f"{d.gain_p:g}", help_d=f"{d.gain_d:g}")
    parser.add_argument(
        "--kp",
        type=_number(0.0, 1e7, open_low=True),
        help=f"PD stiffness K_P in N m/rad (default: {d.K_P:g})",
    )
    parser.add_argument(
        "--kd",
        type=_number(0.0, 1e6, open_low=True),
        help=f"PD damping K_D in N m s/rad (default: {d.K_D:g})",
    )
    parser.add_argument(
        "--T",
        type=_number(0.0, 1.0, open_low=True),
        help=f"compensator sample period in s (default: {d.T:g})",
    )
    parser.add_argument(
        "--k", type=_number(0.0, 1e6), help=f"SR-inverse weighting k, 0 = pseudoinverse (default: {d.k:g})"
    )
    parser.add_argument(
        "--duration",
        type=_number(0.0, 3600.0, open_low=True),
        help=f"simulated time in s (default: {d.duration:g})",
    )
    parser.add_argument(
        "--mass-scale",
        type=_number(1e-3, 100.0),
        default=d.mass_scale,
        help="mass factor of the simulated links only, a model error (default: %(default)g)",
    )
    parser.add_argument(
        "--limiter",
        action="store_true",
        help="scale q̇_c so that the Lyapunov bound of eq. (14) holds (Sec. IV-B)",
    )


def _parser_demo(sub: _Commands) -> None:
    """The ``jacomp demo`` subcommand."""
    demo = sub.add_parser("demo", help="run the three Scara experiments (Sec. III) into one folder")
    _add_scara_options(demo)
    demo.set_defaults(func=_cmd_demo)


def _parser_scara(sub: _Commands) -> None:
    """The ``jacomp scara`` subcommand."""
    from ..experiments.scara import EXPERIMENTS

    scara = sub.add_parser("scara", help="one Scara experiment of Sec. III: a CSV log and a PNG figure")
    scara.add_argument("experiment", choices=EXPERIMENTS)
    _add_scara_options(scara)
    scara.set_defaults(func=_cmd_scara)
