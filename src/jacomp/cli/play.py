"""``jacomp play``, ``jacomp application`` and ``jacomp onset``: walks replayed in MuJoCo, open
loop or with the walking compensator."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, cast

from ..atomic import staged_files
from ..errors import InvalidGain, InvalidParameter, TrajectoryFormatError
from ._common import DEFAULT_OUT, FRACTION, Progress, _Commands, _number, _zmp_summary
from ._files import _outputs

if TYPE_CHECKING:  # the commands import what they use when they run: a quick --help
    from ..models import Robot
    from ..sim import JointPD, ModelErrors, MujocoPlant, SimulationLog
    from ..trajectory.files import Trajectory
    from ..walking import WalkingCompensator
    from ..walking.applications import Application


def _cmd_play(args: argparse.Namespace) -> int:
    from ..models import load_robot
    from ..sim import JointPD, MujocoPlant
    from ..sim.playback import play
    from ..trajectory.files import read_trajectory

    robot = load_robot(args.robot)
    trajectory = read_trajectory(args.trajectory, robot=robot, limits="warn")
    plant = MujocoPlant(robot, errors=_plant_errors(args, robot))
    pd = JointPD(robot, K_P=args.kp, K_D=args.kd)
    _check_pd_timestep(robot, pd, plant)
    walker = _walker(args, robot, trajectory, plant)
    label = f"{robot.name} {'compensated' if walker else 'playback'}"
    result = play(
        robot, trajectory, pd, plant=plant, walker=walker, on_sample=Progress(label), settle=args.settle
    )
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

            from ..atomic import write_atomic

            write_atomic(stage[args.summary], json.dumps(result.summary(), indent=2) + "\n")
            written.append(args.summary)
        if args.gif and _write_gif(robot, result.log, stage[args.gif], T=trajectory.T) is not None:
            written.append(args.gif)
    for path in written:
        print(path)
    return 1 if result.fell else 0


def _write_gif(robot: Robot, log: SimulationLog, path: Path, *, T: float) -> Path | None:
    """The animation of a run, or None (said on stderr) where offscreen rendering cannot run."""
    from ..sim.render import RenderingUnavailable, render_run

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

    from ..sim import ModelErrors, Payload, Slope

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
    from ..walking import FeedbackGains, GroundTruth, StateEstimator, WalkingCompensator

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
            "foot_damping",
        )
        if getattr(args, name) is not None
    }
    if args.ground_truth and args.stance_from != "plan":
        raise InvalidParameter("--stance-from is for the sensors' estimator; --ground-truth has none")
    estimator: StateEstimator = (
        GroundTruth(robot, plant) if args.ground_truth else StateEstimator(robot, stance=args.stance_from)
    )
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
            robot,
            trajectory,
            feedback=args.compensate,
            gains=gains,
            estimator=estimator,
            backend=args.backend,
            stepping=args.stepping,
        )
    except TrajectoryFormatError as exc:  # the plan of a trajectory in memory: name its file
        if exc.path != str(args.trajectory):
            message = str(exc).removeprefix(f"{exc.path}: ")
            raise TrajectoryFormatError(str(args.trajectory), message) from None
        raise


def _cmd_application(args: argparse.Namespace) -> int:
    return _application(cast("Application", args.name), args.output)


def _application(name: Application, output: Path) -> int:
    from ..walking.applications import run_application

    result = run_application(name, output, on_sample=Progress(name))
    for arm, run in (("open loop", result.open_loop), ("compensated", result.compensated)):
        state = "FELL" if run.fell else "stayed up"
        print(
            f"{name:<10} {arm:<12} {state}; on a sole edge {100 * run.edge_fraction:.0f} % of the time, "
            f"CoM at most {1e3 * run.com_error_max:.0f} mm from the plan"
        )
    for path in result.files:
        print(f"{'':<10} {path}")
    if result.no_animation is not None:
        print(f"jacomp: no animation: {result.no_animation}", file=sys.stderr)
    return 1 if result.compensated.fell else 0


def _cmd_onset(args: argparse.Namespace) -> int:
    from ..models import load_robot
    from ..trajectory.files import read_trajectory
    from ..walking.safety import gain_onset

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


def _parser_play(sub: _Commands) -> None:
    """The ``jacomp play`` subcommand."""
    from ..sim import ModelErrors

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
    from ..sim.playback import SETTLE_TIME

    play.add_argument(
        "--settle",
        type=_number(0.0, 60.0),
        default=SETTLE_TIME,
        help="seconds the servos hold the first configuration before the walk (default: %(default)g)",
    )
    play.add_argument(
        "--slope-direction",
        choices=("up", "down", "left", "right"),
        default="up",
        help="where the floor rises, seen from the start heading (default: up)",
    )
    from ..walking import FEEDBACKS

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
        "--foot-damping",
        type=_number(0.0, 1e5),
        help="foot damping D of the loaded ankles, N m s/rad (0: off)",
    )
    play.add_argument(
        "--stepping",
        action=argparse.BooleanOptionalAction,
        help="step adjustment from the DCM on or off (default: the robot description's [walking] stepping)",
    )
    play.add_argument(
        "--ground-truth",
        action="store_true",
        help="feed the simulator's state instead of the sensors (diagnosis)",
    )
    from ..walking.estimator import STANCES

    play.add_argument(
        "--stance-from",
        choices=STANCES,
        default="plan",
        help="the estimator's stance sole: the plan's (default) or the one the F/T sensors say is loaded",
    )
    from ..compensator import BACKENDS

    play.add_argument(
        "--backend",
        choices=BACKENDS,
        help="with --compensate: the compensator's step in Python or in the C++ core (default: core "
        "where jacomp_core is installed)",
    )
    play.add_argument("--log", type=Path, help="write the simulation log as CSV")
    play.add_argument("--summary", type=Path, help="write the run's figures as JSON")
    play.add_argument("--gif", type=Path, help="render an animation (offscreen, OSMesa without a GPU)")
    play.set_defaults(func=_cmd_play)


def _parser_application(sub: _Commands) -> None:
    """The ``jacomp application`` subcommand."""
    from ..walking.applications import APPLICATIONS

    application = sub.add_parser(
        "application",
        help="Sec. II on a walking robot: payload, slope, swing leg outward; a push stepped out (figures)",
    )
    application.add_argument("name", choices=APPLICATIONS)
    application.add_argument(
        "-o", "--output", type=Path, default=DEFAULT_OUT, help="output folder (default: %(default)s)"
    )
    application.set_defaults(func=_cmd_application)


def _parser_onset(sub: _Commands) -> None:
    """The ``jacomp onset`` subcommand."""
    from ..walking.safety import DEFAULT_BISECTION_STEPS, DEFAULT_SEEDS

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
