"""The ``jacomp`` command line."""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, cast, get_args

from . import __version__
from ._validation import MAX_K
from .atomic import staged_files, staged_folder
from .errors import (
    InvalidBracket,
    InvalidGain,
    InvalidParameter,
    InvalidTaskSet,
    JacompError,
    TrajectoryFormatError,
)

if TYPE_CHECKING:  # the commands import what they use when they run: a quick --help
    from .experiments.scara import Experiment, ScaraSettings
    from .models import Robot
    from .sim import JointPD, ModelErrors, MujocoPlant, SimulationLog
    from .sim.playback import Playback
    from .trajectory.files import Trajectory
    from .trajectory.footsteps import GaitParameters
    from .walking import WalkingCompensator
    from .walking.applications import Application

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


def _scara_settings(args: argparse.Namespace) -> ScaraSettings:
    from .experiments.scara import ScaraSettings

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
    from .experiments.scara import plot_experiment, run_experiment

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
    from .experiments.scara import EXPERIMENTS

    print(f"jacomp demo: the three Scara experiments of Sec. III into {args.output}/")
    _run_scara(EXPERIMENTS, args)
    print("\nand a precalculated walk of the 17-DoF humanoid biped17, replayed in MuJoCo:")
    code = _demo_walk(args.output)
    print("\nand Sec. III's 'move swing leg outwards' on that robot, walking (jacomp application swing-out):")
    return max(code, _application("swing-out", args.output))


def _demo_walk(out: Path) -> int:
    from .experiments.demo import demo_walk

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


def _cmd_robots(args: argparse.Namespace) -> int:
    from .models import builtin_robots, load_robot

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


def _gait_parameters(args: argparse.Namespace) -> GaitParameters:
    import math

    from .trajectory.footsteps import GaitParameters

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

    from .models import load_robot
    from .trajectory.figures import plot_footprints, plot_joints
    from .trajectory.files import write_trajectory
    from .trajectory.gait import generate_gait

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


def _gait_figures(out: Path) -> tuple[Path, Path]:
    """The figures ``jacomp gait -o out`` writes beside the walk."""
    stem = out.with_suffix("")
    return Path(f"{stem}_footprints.png"), Path(f"{stem}_joints.png")


def _cmd_check(args: argparse.Namespace) -> int:
    from .models import load_robot
    from .trajectory.check import check_trajectory
    from .trajectory.files import read_trajectory

    robot = load_robot(args.robot)
    trajectory = read_trajectory(args.trajectory, robot=robot, limits="warn")
    report = check_trajectory(robot, trajectory, tolerance=args.tolerance * 1e-3)
    print(f"jacomp check {robot.name} {args.trajectory} ({report.samples} samples)")
    for line in report.lines():
        print(f"  {line}")
    print("  passed" if report.passed else "  FAILED")
    return 0 if report.passed else 1


def _cmd_play(args: argparse.Namespace) -> int:
    from .models import load_robot
    from .sim import JointPD, MujocoPlant
    from .sim.playback import play
    from .trajectory.files import read_trajectory

    robot = load_robot(args.robot)
    trajectory = read_trajectory(args.trajectory, robot=robot, limits="warn")
    plant = MujocoPlant(robot, errors=_plant_errors(args, robot))
    pd = JointPD(robot, K_P=args.kp, K_D=args.kd)
    _check_pd_timestep(robot, pd, plant)
    walker = _walker(args, robot, trajectory, plant)
    label = f"{robot.name} {'compensated' if walker else 'playback'}"
    result = play(robot, trajectory, pd, plant=plant, walker=walker, on_sample=Progress(label))
    state = "FELL" if result.fell else ("stayed up" if robot.floating_base else "played")
    where = ""
    if result.base_final is not None:
        where = "; final base ({:.3f}, {:.3f}, {:.3f}) m; ".format(*result.base_final) + _zmp_summary(result)
    print(
        f"{robot.name} {state}: {result.simulated:.2f} s simulated in {result.wall:.2f} s "
        f"(real-time factor {result.real_time_factor:.1f}){where}"
    )
    written = []
    with staged_files(_outputs(args)) as stage:  # the log, the summary and the animation together
        if args.log:
            result.log.write_csv(stage[args.log])
            written.append(args.log)
        if args.summary:
            import json

            from .atomic import write_atomic

            write_atomic(stage[args.summary], json.dumps(result.summary(), indent=2) + "\n")
            written.append(args.summary)
        if args.gif and _write_gif(robot, result.log, stage[args.gif], T=trajectory.T) is not None:
            written.append(args.gif)
    for path in written:
        print(path)
    return 1 if result.fell else 0


def _write_gif(robot: Robot, log: SimulationLog, path: Path, *, T: float) -> Path | None:
    """The animation of a run, or None (said on stderr) where offscreen rendering cannot run."""
    from .sim.render import RenderingUnavailable, render_run

    try:
        return render_run(robot, log, path, T=T, on_frame=Progress("rendering"))
    except RenderingUnavailable as exc:
        print(f"jacomp: no animation: {exc}", file=sys.stderr)
        return None


def _check_pd_timestep(robot: Robot, pd: JointPD, plant: MujocoPlant) -> None:
    """Refuse PD gains the simulation cannot integrate: the joint servo is explicit in the
    physics step dt, so the joint with the smallest inertia M_jj (with its armature) oscillates
    at ω = sqrt(K_P / M_jj) and the step is stable only for ω dt < 2 and K_D dt / M_jj < 2
    (semi-implicit Euler on a mass-spring-damper)."""
    import numpy as np

    armature = robot.control.armature if robot.control else 0.0
    M = robot.mass_matrix(robot.q0)[robot.idx_v, robot.idx_v] + armature
    dt = plant.timestep
    stiff = np.sqrt(pd.K_P / M) * dt
    damped = pd.K_D / M * dt
    worst = int(np.argmax(np.maximum(stiff / 2, damped / 2)))
    if stiff[worst] >= 2 or damped[worst] >= 2:
        largest = 4 * M[worst] / dt**2
        raise InvalidGain(
            f"K_P = {pd.K_P[worst]:g} N m/rad, K_D = {pd.K_D[worst]:g} N m s/rad: the joint PD of "
            f"{robot.joint_names[worst]} (inertia {M[worst]:.3g} kg m²) is unstable at the simulation's "
            f"timestep {dt * 1e3:g} ms (largest stable K_P {largest:.3g}, K_D {2 * M[worst] / dt:.3g}); "
            f"lower --kp / --kd"
        )


def _plant_errors(args: argparse.Namespace, robot: Robot) -> ModelErrors:
    """The plant-only errors of ``jacomp play``: mass factor, torso payload, slope."""
    import math

    from .sim import ModelErrors, Payload, Slope

    payload = None
    if args.payload:
        total = sum(inertia.mass for inertia in robot.model.inertias)
        body = "torso" if "torso" in robot.frames else "base"
        payload = Payload(args.payload * total, body)
    slope = Slope(math.radians(args.slope), args.slope_direction) if args.slope else None
    return ModelErrors(mass_scale=args.mass_scale, payload=payload, slope=slope)


def _walker(
    args: argparse.Namespace, robot: Robot, trajectory: Trajectory, plant: MujocoPlant
) -> WalkingCompensator | None:
    """The walking compensator of ``jacomp play --compensate``, or None."""
    if args.compensate is None:
        return None
    from .walking import FeedbackGains, GroundTruth, WalkingCompensator

    overrides = {
        name: getattr(args, name)
        for name in (
            "gain_p",
            "learning_rate",
            "lateral_learning_rate",
            "offset_limit",
            "posture_gain",
            "landing_gain",
            "attitude_gain",
            "attitude_damping",
        )
        if getattr(args, name) is not None
    }
    estimator = GroundTruth(robot, plant) if args.ground_truth else None
    gains = FeedbackGains.for_robot(robot, **overrides)
    T = trajectory.T  # the walker's period
    if gains.gain_p * T >= 2:  # forward Euler of Δẋ = Γ_P Δx: |1 - Γ_P T| < 1
        raise InvalidGain(
            f"--gain-p {gains.gain_p:g} 1/s: Γ_P T = {gains.gain_p * T:g} >= 2 at the compensation period "
            f"T = {T * 1e3:g} ms, so the sampled CoM correction overshoots and diverges; take "
            f"Γ_P < {2 / T:g} 1/s"
        )
    try:
        return WalkingCompensator(
            robot, trajectory, feedback=args.compensate, gains=gains, estimator=estimator
        )
    except TrajectoryFormatError as exc:  # the plan of a trajectory in memory: name its file
        if exc.path != str(args.trajectory):
            message = str(exc).removeprefix(f"{exc.path}: ")
            raise TrajectoryFormatError(str(args.trajectory), message) from None
        raise


def _cmd_application(args: argparse.Namespace) -> int:
    return _application(cast("Application", args.name), args.output)


def _application(name: Application, output: Path) -> int:
    from .walking.applications import run_application

    result = run_application(name, output, on_sample=Progress(name))
    for arm, run in (("open loop", result.open_loop), ("compensated", result.compensated)):
        state = "FELL" if run.fell else "stayed up"
        print(
            f"{name:<10} {arm:<12} {state}; on a sole edge {100 * run.edge_fraction:.0f} % of the time, "
            f"CoM at most {1e3 * run.com_error_max:.0f} mm from the plan"
        )
    for path in result.files:
        print(f"{'':<10} {path}")
    return 1 if result.compensated.fell else 0


def _cmd_onset(args: argparse.Namespace) -> int:
    from .models import load_robot
    from .trajectory.files import read_trajectory
    from .walking.safety import gain_onset

    robot = load_robot(args.robot)
    trajectory = read_trajectory(args.trajectory, robot=robot, limits="warn")
    walk = lambda value, seed, fell: print(  # noqa: E731
        f"  {args.gain} = {value:.4g}, walk {seed}: {'FELL' if fell else 'up'}", file=sys.stderr, flush=True
    )
    onset = gain_onset(
        robot,
        trajectory,
        gain=args.gain,
        upper=args.upper,
        seeds=args.seeds,
        iterations=args.iterations,
        on_walk=walk,
    )
    beyond = f", a fall at {onset.unsafe:.4g}" if onset.unsafe is not None else " (the upper bound)"
    print(
        f"{robot.name}: {args.gain} safe up to {onset.safe:.4g}{beyond}; "
        f"in the description: [walking] safe_{args.gain} = {onset.safe:.4g}"
    )
    return 0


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


def _cmd_analyze(args: argparse.Namespace) -> int:
    import time

    from .analysis.report import write_report
    from .analysis.trajectory_analysis import DEFAULT_TASK_SETS, analyze_trajectory
    from .models import load_robot
    from .trajectory.files import read_trajectory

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

    from .analysis.jacobians import tasks_from_spec
    from .analysis.stability import certificate, largest_stable_gain
    from .models import load_robot
    from .sim import JointPD
    from .tasks import Constraint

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


def _cmd_db(args: argparse.Namespace) -> int:
    from .trajectory.database import build_database, open_database

    if args.action == "build":
        from .models import load_robot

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
        from .trajectory.files import write_trajectory

        with staged_files([args.output]) as stage:
            write_trajectory(db.load(entry), stage[args.output])
        print(args.output)
    return 0


def _cmd_trials(args: argparse.Namespace) -> int:
    from .trials import run_campaign
    from .trials.progress import ProgressLine
    from .trials.report import text_table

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


def _add_scara_options(parser: argparse.ArgumentParser) -> None:
    from .experiments.scara import Plane, ScaraSettings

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


def _parser_demo(sub: _Commands) -> None:
    """The ``jacomp demo`` subcommand."""
    demo = sub.add_parser("demo", help="run the three Scara experiments (Sec. III) into one folder")
    _add_scara_options(demo)
    demo.set_defaults(func=_cmd_demo)


def _parser_scara(sub: _Commands) -> None:
    """The ``jacomp scara`` subcommand."""
    from .experiments.scara import EXPERIMENTS

    scara = sub.add_parser("scara", help="one Scara experiment of Sec. III: a CSV log and a PNG figure")
    scara.add_argument("experiment", choices=EXPERIMENTS)
    _add_scara_options(scara)
    scara.set_defaults(func=_cmd_scara)


def _parser_robots(sub: _Commands) -> None:
    """The ``jacomp robots`` subcommand."""
    robots = sub.add_parser("robots", help="list the built-in robot descriptions")
    robots.set_defaults(func=_cmd_robots)


def _parser_gait(sub: _Commands) -> None:
    """The ``jacomp gait`` subcommand."""
    from .trajectory.dynamics_filter import DEFAULT_ITERATIONS
    from .trajectory.footsteps import GaitParameters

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
    from .trajectory.check import DEFAULT_TOLERANCE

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


def _parser_play(sub: _Commands) -> None:
    """The ``jacomp play`` subcommand."""
    from .sim import ModelErrors

    play = sub.add_parser("play", help="replay a trajectory in MuJoCo under joint PD control")
    play.add_argument("robot")
    play.add_argument("trajectory", type=Path)
    play.add_argument(
        "--kp",
        type=_number(0.0, 1e7, open_low=True),
        default=None,
        help="PD stiffness in N m/rad (default: the robot's)",
    )
    play.add_argument(
        "--kd",
        type=_number(0.0, 1e6, open_low=True),
        default=None,
        help="PD damping in N m s/rad (default: the robot's)",
    )
    play.add_argument(
        "--mass-scale",
        type=_number(1e-3, 100.0),
        default=ModelErrors().mass_scale,
        help="plant-only mass factor (default: %(default)g)",
    )
    play.add_argument(
        "--payload",
        type=_number(0.0, 5.0),
        default=0.0,
        help="plant-only torso payload, fraction of the total mass",
    )
    play.add_argument(
        "--slope", type=_number(0.0, 29.9), default=0.0, help="floor slope in degrees (default: flat)"
    )
    play.add_argument(
        "--slope-direction",
        choices=("up", "down", "left", "right"),
        default="up",
        help="where the floor rises, seen from the start heading (default: up)",
    )
    from .walking import FEEDBACKS

    play.add_argument(
        "--compensate",
        choices=FEEDBACKS,
        help="walking compensation with this CoM feedback law (default: open loop); gains default "
        "to the robot description's [walking]",
    )
    play.add_argument("--gain-p", type=_number(0.0, 1e3, open_low=True), help="Γ_P of the CoM task, 1/s")
    play.add_argument("--learning-rate", type=FRACTION, help="forward step-to-step learning rate, 0..1")
    play.add_argument("--lateral-learning-rate", type=FRACTION, help="sideways learning rate, 0..1")
    play.add_argument("--offset-limit", type=_number(0.0, 0.5), help="largest CoM offset, m")
    play.add_argument("--posture-gain", type=_number(0.0, 1e3), help="null-space return of Δq to zero, 1/s")
    play.add_argument(
        "--landing-gain", type=_number(0.0, 1e3), help="swing sole landing attitude gain, 1/s (0: off)"
    )
    play.add_argument(
        "--attitude-gain", type=_number(0.0, 1e3), help="body attitude (IMU tilt) task gain K_A, 1/s (0: off)"
    )
    play.add_argument(
        "--attitude-damping", type=_number(0.0, 1e3), help="body attitude damping D_A on the gyroscope"
    )
    play.add_argument(
        "--ground-truth",
        action="store_true",
        help="feed the simulator's state instead of the sensors (diagnosis)",
    )
    play.add_argument("--log", type=Path, help="write the simulation log as CSV")
    play.add_argument("--summary", type=Path, help="write the run's figures as JSON")
    play.add_argument("--gif", type=Path, help="render an animation (offscreen, OSMesa without a GPU)")
    play.set_defaults(func=_cmd_play)


def _parser_application(sub: _Commands) -> None:
    """The ``jacomp application`` subcommand."""
    from .walking.applications import APPLICATIONS

    application = sub.add_parser(
        "application", help="Sec. II on a walking robot: payload, slope, swing leg outward (figures)"
    )
    application.add_argument("name", choices=APPLICATIONS)
    application.add_argument(
        "-o", "--output", type=Path, default=DEFAULT_OUT, help="output folder (default: %(default)s)"
    )
    application.set_defaults(func=_cmd_application)


def _parser_onset(sub: _Commands) -> None:
    """The ``jacomp onset`` subcommand."""
    from .walking.safety import DEFAULT_BISECTION_STEPS, DEFAULT_SEEDS

    onset = sub.add_parser(
        "onset", help="the largest safe walking-compensation gain, by bisection in simulation"
    )
    onset.add_argument("robot")
    onset.add_argument("trajectory", type=Path, help="a walk with its plan columns (jacomp gait)")
    onset.add_argument("--gain", default="learning_rate", help="a FeedbackGains field (default: %(default)s)")
    onset.add_argument(
        "--upper",
        type=_number(0.0, 1e3, open_low=True),
        default=1.0,
        help="upper end of the search (default: 1)",
    )
    onset.add_argument(
        "--seeds",
        type=_number(1, 1000, integer=True),
        default=DEFAULT_SEEDS,
        help="nominal walks per value (default: %(default)s)",
    )
    onset.add_argument(
        "--iterations",
        type=_number(1, 50, integer=True),
        default=DEFAULT_BISECTION_STEPS,
        help="bisection steps (default: %(default)s)",
    )
    onset.set_defaults(func=_cmd_onset)


def _parser_analyze(sub: _Commands) -> None:
    """The ``jacomp analyze`` subcommand."""
    from .analysis.conditioning import DEFAULT_GAMMA_BUDGET
    from .analysis.trajectory_analysis import DEFAULT_K_VALUES, DEFAULT_TASK_SETS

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
    from .compensator import DEFAULT_T
    from .inverses import DEFAULT_K
    from .sim.pd import DEFAULT_K_D, DEFAULT_K_P
    from .tasks import DEFAULT_GAIN_D, DEFAULT_GAIN_P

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


_FOLDER_OUTPUTS = {"demo", "scara", "analyze", "application", "trials", "build"}
"""Commands (or db actions) whose ``--output`` is a folder."""


def _outputs(args: argparse.Namespace) -> list[Path]:
    """Every file a command writes (not folders): ``-o``, ``--log``, ``--summary``, ``--gif``
    and the figures ``jacomp gait`` writes beside its walk."""
    files = [
        getattr(args, name)
        for name in ("log", "summary", "gif")
        if isinstance(getattr(args, name, None), Path)
    ]
    output = getattr(args, "output", None)
    if isinstance(output, Path) and not _writes_folder(args):
        files.insert(0, output)
        if args.command == "gait" and not args.no_plots:
            files.extend(_gait_figures(output))
    return files


def _writes_folder(args: argparse.Namespace) -> bool:
    return args.command in _FOLDER_OUTPUTS or getattr(args, "action", None) == "build"


def _inputs(args: argparse.Namespace) -> list[tuple[str, Path]]:
    """Every file a command reads, with what it is: the trajectory, the campaign, a description
    and the URDF and SRDF it points to, a database's files."""
    from .models.description import description_files

    inputs = [
        (name, getattr(args, name))
        for name in ("trajectory", "config")
        if isinstance(getattr(args, name, None), Path)
    ]
    robot = getattr(args, "robot", None)
    if isinstance(robot, str) and robot.endswith(".toml"):
        inputs.append(("robot description", Path(robot)))
        inputs.extend(("file of the robot description", f) for f in description_files(robot))
    database = getattr(args, "database", None)
    if isinstance(database, str) and Path(database).is_dir():
        inputs.extend(("file of the database", f) for f in sorted(Path(database).iterdir()) if f.is_file())
    return inputs


def _refuse_overwriting_inputs(args: argparse.Namespace) -> None:
    """No output may replace an input: compare the resolved paths of the command's files (for
    an output folder, any input inside it); every output must be writable (checked first, so
    that a run of minutes does not end in a refusal)."""
    from .atomic import check_writable

    inputs = _inputs(args)
    outputs = [
        (f"--{name}" if name != "output" else "-o", getattr(args, name))
        for name in ("log", "summary", "gif", "output")
        if isinstance(getattr(args, name, None), Path)
    ]
    if any(option == "-o" for option, _ in outputs) and args.command == "gait" and not args.no_plots:
        outputs.extend(("-o (its figure)", figure) for figure in _gait_figures(args.output))
    folder = _writes_folder(args)
    for what, source in inputs:
        for option, target in outputs:
            if target.resolve() == source.resolve():
                raise InvalidParameter(
                    f"{option} {target} is the input {source} ({what}): choose another output file"
                )
            if folder and option == "-o" and target.resolve() in source.resolve().parents:
                raise InvalidParameter(
                    f"-o {target} holds the input {source} ({what}), which the run's files could replace: "
                    f"choose another output folder"
                )
    for i, (option, target) in enumerate(outputs):
        for other, second in outputs[i + 1 :]:
            if target.resolve() == second.resolve():
                raise InvalidParameter(f"{option} and {other} are the same file {target}: give each its own")
    for option, target in outputs:
        check_writable(target, folder=folder and option == "-o")


def main(argv: Sequence[str] | None = None) -> int:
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


if __name__ == "__main__":
    sys.exit(main())
