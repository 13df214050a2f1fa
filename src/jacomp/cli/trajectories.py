"""``jacomp gait``, ``jacomp check`` and ``jacomp db``: generating, checking and selecting walks."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from ..atomic import staged_files
from ..errors import InvalidParameter
from ._common import Progress, _Commands, _number
from ._files import _gait_figures, _outputs

if TYPE_CHECKING:  # the commands import what they use when they run: a quick --help
    from ..trajectory.footsteps import GaitParameters


def _gait_parameters(args: argparse.Namespace) -> GaitParameters:
    import math

    from ..trajectory.footsteps import GaitParameters

    if args.length is not None and args.length > 0 and args.steps == 1:
        raise InvalidParameter(
            f"--length {args.length:g} with --steps 1: a walk of one step has no step length (its one "
            f"step brings the feet side by side); give --steps 2 or more"
        )
    return GaitParameters(
        steps=args.steps,
        length=GaitParameters().length if args.length is None else args.length,
        width=args.width,
        duration=args.duration,
        double_support=args.double_support,
        clearance=args.clearance,
        turn=math.radians(args.turn),
    )


def _cmd_gait(args: argparse.Namespace) -> int:
    import time

    from ..models import load_robot
    from ..trajectory.figures import plot_footprints, plot_joints
    from ..trajectory.files import write_trajectory
    from ..trajectory.gait import generate_gait

    robot = load_robot(args.robot)
    parameters = _gait_parameters(args)
    start = time.perf_counter()
    gait = generate_gait(
        robot, parameters, dynamics_filter=args.dynamics_filter, on_progress=Progress(f"{robot.name} gait")
    )
    elapsed = time.perf_counter() - start
    out: Path = args.output
    with staged_files(_outputs(args)) as stage:  # the walk and its figures together, or nothing
        write_trajectory(gait.trajectory, stage[out])
        if not args.no_plots:
            footprints, joints = _gait_figures(out)
            plot_footprints(robot, gait.trajectory, stage[footprints])
            plot_joints(gait.trajectory, stage[joints], title=f"{robot.name}: {out.name}")
    before, after = gait.filter_residuals[0], gait.zmp_residual
    print(
        f"{out}: {len(gait.trajectory)} samples at {gait.trajectory.T * 1e3:g} ms, "
        f"{gait.trajectory.duration:.2f} s, generated in {elapsed:.2f} s "
        f"(IK residual {gait.ik_residual:.1e}; multibody ZMP - plan: median {after.median * 1e3:.2f} mm, "
        f"worst {after.worst * 1e3:.1f} mm after {len(gait.filter_residuals) - 1} filter passes, "
        f"{before.median * 1e3:.2f} mm and {before.worst * 1e3:.1f} mm before)"
    )
    if not args.no_plots:
        print("\n".join(map(str, _gait_figures(out))))
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from ..models import load_robot
    from ..trajectory.check import check_trajectory
    from ..trajectory.files import read_trajectory

    robot = load_robot(args.robot)
    trajectory = read_trajectory(args.trajectory, robot=robot, limits="warn")
    report = check_trajectory(robot, trajectory, tolerance=args.tolerance * 1e-3)
    print(f"jacomp check {robot.name} {args.trajectory} ({report.samples} samples)")
    for line in report.lines():
        print(f"  {line}")
    print("  passed" if report.passed else "  FAILED")
    return 0 if report.passed else 1


def _cmd_db(args: argparse.Namespace) -> int:
    from ..trajectory.database import build_database, open_database

    if args.action == "build":
        from ..models import load_robot

        robot = load_robot(args.robot)
        bars: dict[str, Progress] = {}
        db = build_database(
            robot, args.output, on_progress=lambda name, k, n: bars.setdefault(name, Progress(name))(k, n)
        )
        print(f"{db.root}: {len(db.entries)} gaits for {db.robot}")
        return 0
    db = open_database(args.database)
    if args.action == "list":
        print(f"{db.root} ({db.robot}, {len(db.entries)} gaits)")
        print(
            f"  {'name':<20} {'steps':>5} {'length':>7} {'width':>6} {'turn':>6} {'T_step':>6}  description"
        )
        for e in db.entries:
            print(
                f"  {e.name:<20} {e.steps:>5} {e.length:>7.3f} {e.width:>6.3f} "
                f"{e.turn * 57.29577951308232:>5.1f}° {e.duration:>6.2f}  {e.description}"
            )
        return 0
    import math

    entry = db.select(
        length=args.length, width=args.width, turn=None if args.turn is None else math.radians(args.turn)
    )
    print(f"{entry.name}: {db.root / entry.file} ({entry.description})")
    if args.output:
        from ..trajectory.files import write_trajectory

        with staged_files([args.output]) as stage:
            write_trajectory(db.load(entry), stage[args.output])
        print(args.output)
    return 0


def _parser_gait(sub: _Commands) -> None:
    """The ``jacomp gait`` subcommand."""
    from ..trajectory.dynamics_filter import DEFAULT_ITERATIONS
    from ..trajectory.footsteps import GaitParameters

    g = GaitParameters()
    gait = sub.add_parser("gait", help="generate a walk: ZMP preview control + whole-body IK, at 4 ms")
    gait.add_argument("robot", help="built-in robot name or description file (.toml)")
    gait.add_argument(
        "--steps",
        type=_number(1, 1000, integer=True),
        default=g.steps,
        help="number of steps (default: %(default)s)",
    )
    gait.add_argument(
        "--length", type=_number(0.0, 1.0), default=None, help=f"step length in m (default: {g.length:g})"
    )
    gait.add_argument(
        "--width",
        type=_number(0.0, 2.0, open_low=True),
        default=None,
        help="feet distance in m (default: as in q0)",
    )
    gait.add_argument(
        "--duration",
        type=_number(0.0, 10.0, open_low=True),
        default=g.duration,
        help="step time in s (default: %(default)s)",
    )
    gait.add_argument(
        "--double-support",
        type=_number(0.0, 10.0, open_low=True),
        default=g.double_support,
        help="double-support time in s (default: %(default)s)",
    )
    gait.add_argument(
        "--clearance",
        type=_number(0.0, 0.5),
        default=g.clearance,
        help="swing foot height in m (default: %(default)s)",
    )
    gait.add_argument(
        "--turn",
        type=_number(-45.0, 45.0),
        default=0.0,
        help="heading change per step in degrees (default: 0)",
    )
    gait.add_argument(
        "--dynamics-filter",
        type=_number(0, 10, integer=True),
        default=DEFAULT_ITERATIONS,
        metavar="N",
        help="passes of Kajita's dynamics filter on the CoM, 0: none (default: %(default)s)",
    )
    gait.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("walk.csv"),
        help="trajectory file, .csv or .npz (default: %(default)s)",
    )
    gait.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    gait.set_defaults(func=_cmd_gait)


def _parser_check(sub: _Commands) -> None:
    """The ``jacomp check`` subcommand."""
    from ..trajectory.check import DEFAULT_TOLERANCE

    check = sub.add_parser(
        "check", help="validate a walk: plan reproduction, contacts, multibody ZMP, limits"
    )
    check.add_argument("robot")
    check.add_argument("trajectory", type=Path)
    check.add_argument(
        "--tolerance",
        type=_number(0.0, 1000.0, open_low=True),
        default=DEFAULT_TOLERANCE * 1e3,
        help="kinematic tolerance in mm (default: %(default)g)",
    )
    check.set_defaults(func=_cmd_check)


def _parser_db(sub: _Commands) -> None:
    """The ``jacomp db`` subcommand."""
    db = sub.add_parser("db", help="step databases: list, select, build")
    db_sub = db.add_subparsers(dest="action", required=True, metavar="ACTION")
    db_list = db_sub.add_parser("list", help="list the gaits of a database")
    db_list.add_argument(
        "database", nargs="?", default="biped17", help="folder or built-in name (default: biped17)"
    )
    db_select = db_sub.add_parser("select", help="the gait nearest to the given criteria")
    db_select.add_argument("database", nargs="?", default="biped17")
    db_select.add_argument("--length", type=_number(0.0, 1.0), help="step length in m")
    db_select.add_argument("--width", type=_number(0.0, 2.0, open_low=True), help="feet distance in m")
    db_select.add_argument("--turn", type=_number(-45.0, 45.0), help="heading change per step in degrees")
    db_select.add_argument("-o", "--output", type=Path, help="copy the selected trajectory to this file")
    db_build = db_sub.add_parser("build", help="generate the default set of gaits into a folder")
    db_build.add_argument("robot")
    db_build.add_argument("-o", "--output", type=Path, required=True)
    db.set_defaults(func=_cmd_db)
