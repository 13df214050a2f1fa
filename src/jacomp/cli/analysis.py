"""``jacomp analyze`` and ``jacomp stability``: conditioning along a trajectory (Figs. 6-10) and
the linearised sampled closed loop."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from .._validation import MAX_K
from ..atomic import staged_folder
from ..errors import InvalidBracket, InvalidParameter, InvalidTaskSet
from ._common import MAX_SAMPLES, Progress, _add_gains, _Commands, _floats, _number, _run_name

if TYPE_CHECKING:  # the commands import what they use when they run: a quick --help
    from ..models import Robot


def _cmd_analyze(args: argparse.Namespace) -> int:
    import time

    from ..analysis.report import write_report
    from ..analysis.trajectory_analysis import DEFAULT_TASK_SETS, analyze_trajectory
    from ..models import load_robot
    from ..trajectory.files import read_trajectory

    robot = load_robot(args.robot)
    trajectory = read_trajectory(args.trajectory, robot=robot, limits="warn")
    if args.T is not None:
        samples = trajectory.duration / args.T + 1
        if samples > MAX_SAMPLES:
            raise InvalidParameter(
                f"--T {args.T:g}: {samples:.3g} samples over the trajectory's "
                f"{trajectory.duration:g} s, more than {MAX_SAMPLES}; take a longer period"
            )
        trajectory = trajectory.resample(args.T)
    task_sets = args.tasks or (DEFAULT_TASK_SETS if robot.floating_base else ())
    if not task_sets:
        raise InvalidTaskSet(
            f"{robot.name} has a fixed base: name the tasks, "
            f"e.g. --tasks {next(iter(robot.frames), 'frame')}:xy"
        )
    start = time.perf_counter()
    analysis = analyze_trajectory(
        robot,
        trajectory,
        task_sets=task_sets,
        constraints=args.constraints,
        k_values=_floats(args.k, "--k", low=0.0, high=MAX_K),
        gamma_budget=args.gamma_budget,
        name=args.trajectory.name,
        on_progress=Progress("Jacobians"),
    )
    with staged_folder(args.output, run=_run_name(args)) as stage:  # all of a run's files, or none
        report = args.output / write_report(analysis, stage).name
    elapsed = time.perf_counter() - start
    s = analysis.series
    print(
        f"{robot.name} {args.trajectory.name}: {len(analysis.t)} samples, m = {analysis.rows}, "
        f"analysed in {elapsed:.2f} s"
    )
    kappa = sorted(s["kappa"])
    print(
        f"  κ of J# (eq. 5): min {kappa[0]:.3g}, median {kappa[len(kappa) // 2]:.3g}, max {kappa[-1]:.3g}; "
        f"Δ (eq. 6) max {s['delta'].max():.3g}"
    )
    print(f"  recommended k = {analysis.recommendation.k:g}: {analysis.recommendation.rule}")
    print(f"  {report}")
    return 0


def _cmd_stability(args: argparse.Namespace) -> int:
    import numpy as np

    from ..analysis.jacobians import tasks_from_spec
    from ..analysis.stability import certificate, largest_stable_gain
    from ..models import load_robot
    from ..sim import JointPD
    from ..tasks import Constraint

    robot = load_robot(args.robot, mount=args.mount)
    tasks = tasks_from_spec(robot, args.tasks)
    constraints = (
        [Constraint(t) for t in tasks_from_spec(robot, args.constraints)] if args.constraints else []
    )
    q = robot.q0 if args.q is None else robot.configuration(_joint_angles(robot, args.q))
    pd = JointPD(robot, K_P=args.kp, K_D=args.kd)  # the robot's gains unless given
    common = dict(
        q=q,
        K_P=pd.K_P,
        K_D=pd.K_D,
        gain_d=args.gain_d,
        T=args.T,
        k=args.k,
        gravity_compensation=args.gravity_compensation,
    )
    result = certificate(robot, tasks, constraints, gain_p=args.gain_p, **common)
    try:
        limit: float | None = largest_stable_gain(robot, tasks, constraints, **common)
    except InvalidBracket:  # the search's bracket, said in the options' words after the verdict
        limit = None
        low_stable = certificate(robot, tasks, constraints, gain_p=GAMMA_P_SEARCH[0], **common).stable
    verdict = "STABLE" if result.stable else "UNSTABLE"
    print(
        f"{robot.name}, tasks {args.tasks}{', constraints ' + args.constraints if args.constraints else ''}, "
        f"at q = {np.array2string(robot.joints(q), precision=3)}"
    )
    print(
        f"  K_P = {pd.K_P[0]:g}, K_D = {pd.K_D[0]:g}, Γ_P = {args.gain_p:g}, Γ_D = {args.gain_d:g}, "
        f"T = {args.T * 1e3:g} ms, k = {args.k:g}"
    )
    print(
        f"  sampled closed loop: {verdict}, spectral radius {result.spectral_radius:.6f} "
        f"({result.structural_count} structural eigenvalues at 1 from the redundancy excluded)"
    )
    top = ", ".join(f"{abs(e):.4f}∠{np.degrees(np.angle(e)):.1f}°" for e in result.eigenvalues[:6])
    print(f"  largest |eigenvalues|: {top}")
    if limit is None:
        settings = (
            f"K_P = {pd.K_P[0]:g}, K_D = {pd.K_D[0]:g}, Γ_D = {args.gain_d:g}, T = {args.T:g} s, "
            f"k = {args.k:g}"
        )
        low, high = GAMMA_P_SEARCH
        if low_stable:
            raise InvalidBracket(
                f"stable for every Γ_P up to {high:g} 1/s with {settings}: no largest stable Γ_P in the "
                f"search range [{low:g}, {high:g}] (--gain-p goes up to 1e4)"
            )
        raise InvalidBracket(
            f"unstable already at Γ_P = {low:g} 1/s with {settings}: no stable task gain; lower "
            f"--kp, --gain-d or --k, or check the model's masses"
        )
    print(f"  largest stable Γ_P: {limit:.3f} 1/s ({limit / args.gain_p:.2f} × the given Γ_P)")
    return 0 if result.stable else 1


GAMMA_P_SEARCH = (0.1, 1000.0)
"""The Γ_P range (1/s) `largest_stable_gain` searches (its defaults ``low`` and ``high``)."""


def _joint_angles(robot: Robot, text: str) -> list[float]:
    """``--q``: one angle per joint in rad (m for a prismatic joint), within the URDF's limits."""
    values = _floats(text, "--q")
    if len(values) != robot.n_joints:
        raise InvalidParameter(
            f"--q: expected {robot.n_joints} joint angles for {robot.name}, got {len(values)}"
        )
    lower = robot.model.lowerPositionLimit[robot.idx_q]
    upper = robot.model.upperPositionLimit[robot.idx_q]
    for name, value, a, b in zip(robot.joint_names, values, lower, upper):
        if a < b and not a <= value <= b:
            raise InvalidParameter(
                f"--q: {name} = {value:g} rad is beyond its limit [{a:g}, {b:g}]: the robot cannot be there"
            )
    return values


def _parser_analyze(sub: _Commands) -> None:
    """The ``jacomp analyze`` subcommand."""
    from ..analysis.conditioning import DEFAULT_GAMMA_BUDGET
    from ..analysis.trajectory_analysis import DEFAULT_K_VALUES, DEFAULT_TASK_SETS

    analyze = sub.add_parser(
        "analyze", help="conditioning along a trajectory (Figs. 6-10), k rule, HTML report"
    )
    analyze.add_argument("robot")
    analyze.add_argument("trajectory", type=Path)
    analyze.add_argument(
        "--tasks",
        action="append",
        help="a task set such as 'com:xy,swing_sole:xyz' (repeat for Fig. 7; the first is "
        f"the primary; default for a biped: {' and '.join(map(repr, DEFAULT_TASK_SETS))})",
    )
    analyze.add_argument(
        "--constraints", default="", help="held points stacked below the tasks, e.g. 'foot:xy'"
    )
    analyze.add_argument(
        "--k",
        default=",".join(f"{k:g}" for k in DEFAULT_K_VALUES),
        help="SR weightings (default: %(default)s)",
    )
    analyze.add_argument(
        "--gamma-budget",
        type=_number(0.0, 1e6, open_low=True),
        default=DEFAULT_GAMMA_BUDGET,
        help="accuracy budget of the k rule, Γ on 95%% of the samples (default: %(default)s)",
    )
    period = _number(0.0, 1.0, open_low=True)
    analyze.add_argument("--T", type=period, help="resample the trajectory to this sample period in s first")
    analyze.add_argument("--period", dest="T", type=period, help=argparse.SUPPRESS)  # its former name
    analyze.add_argument(
        "-o", "--output", type=Path, default=Path("report"), help="folder (default: %(default)s)"
    )
    analyze.set_defaults(func=_cmd_analyze)


def _parser_stability(sub: _Commands) -> None:
    """The ``jacomp stability`` subcommand."""
    from ..compensator import DEFAULT_T
    from ..inverses import DEFAULT_K
    from ..sim.pd import DEFAULT_K_D, DEFAULT_K_P
    from ..tasks import DEFAULT_GAIN_D, DEFAULT_GAIN_P

    stability = sub.add_parser(
        "stability", help="linearised sampled closed loop: eigenvalues, largest stable Γ_P"
    )
    stability.add_argument("robot", nargs="?", default="scara4", help="a fixed-base robot (default: scara4)")
    stability.add_argument("--tasks", default="foot:xy", help="task set (default: %(default)s)")
    stability.add_argument("--constraints", default="", help="held points, e.g. 'foot:xy'")
    stability.add_argument("--q", help="joint angles in rad, comma-separated (default: the posture q0)")
    stability.add_argument("--mount", help="a mount of the description, e.g. vertical for scara4")
    stability.add_argument(
        "--kp",
        type=_number(0.0, 1e7, open_low=True),
        help=f"K_P (default: the robot's, else {DEFAULT_K_P:g})",
    )
    stability.add_argument(
        "--kd",
        type=_number(0.0, 1e6, open_low=True),
        help=f"K_D (default: the robot's, else {DEFAULT_K_D:g})",
    )
    _add_gains(
        stability, gain_p=DEFAULT_GAIN_P, gain_d=DEFAULT_GAIN_D, help_p="%(default)s", help_d="%(default)s"
    )
    stability.add_argument(
        "--T",
        type=_number(0.0, 1.0, open_low=True),
        default=DEFAULT_T,
        help="sample period in s (default: %(default)s)",
    )
    stability.add_argument(
        "--k", type=_number(0.0, 1e6), default=DEFAULT_K, help="SR weighting (default: %(default)s)"
    )
    stability.add_argument("--gravity-compensation", action="store_true", help="the PD adds g(q) (eq. 11)")
    stability.set_defaults(func=_cmd_stability)
