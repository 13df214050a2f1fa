"""The applications of Sec. II on a walking robot, and a push stepped out (issue 12), open loop
against compensated, as figures.

- ``payload``: a load the model lacks (30 % of biped17's mass behind its torso). The ``zmp`` law
  learns the CoM offset that brings the measured ZMP back onto the plan.
- ``slope``: a flat-ground gait walked 5° uphill. The ``com`` law shifts the CoM forward uphill,
  as Sec. II proposes, so that less of the step database has to be precalculated.
- ``swing-out``: a narrow-stance gait (feet 8 cm apart) on a plant whose soles are 15 % wider
  than the model's (pads): open loop, the swing foot strikes the stance foot; the compensator
  moves the swing leg outward (Sec. III) by 1 cm.
- ``push``: Talos pushed sideways on the pelvis in mid single support (issue 12). Open loop it
  falls; with its default compensation (the ``zmp`` law, body and landing attitude and step
  adjustment, `jacomp.walking.stepping`) the swing foot lands where the DCM says and the walk
  goes on. Its figure shows the footprints planned and taken and the DCM (the instantaneous
  capture point) of both runs; where offscreen rendering runs, each run is also animated
  (``push-open-loop.gif``, ``push-compensated.gif``).

Each writes ``<name>.png``, ``<name>-open-loop.csv``, ``<name>-compensated.csv`` and
``<name>.json`` (both summaries) into a folder.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Literal, NamedTuple, cast, get_args

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..atomic import save_figure, staged_folder, write_atomic
from ..errors import InvalidParameter
from ..models import load_robot
from ..models.robot import Robot
from ..sim import JointPD, ModelErrors, MujocoPlant, Payload, Push, Slope
from ..sim.loop import ContactLog
from ..sim.playback import Playback, play
from ..sim.render import RenderingUnavailable, render_run
from ..trajectory.figures import draw_footprint, planned_footprints
from ..trajectory.files import Trajectory
from ..trajectory.footsteps import SIDES, GaitParameters
from ..trajectory.gait import generate_gait
from .compensator import WalkingCompensator
from .feedback import Feedback
from .plan import WalkPlan

__all__ = ["APPLICATIONS", "Application", "ApplicationResult", "run_application"]

Application = Literal["payload", "slope", "swing-out", "push"]
"""The applications of Sec. II on a walking robot."""
APPLICATIONS: tuple[str, ...] = get_args(Application)
"""Every `Application`."""


class _Setting(NamedTuple):
    gait: GaitParameters
    errors: Callable[[float, WalkPlan], ModelErrors]
    """The plant's errors for the robot's total mass (kg) and the walk's plan."""
    feedback: Feedback | None
    """The CoM law (None: the robot description's)."""
    swing_outward: float = 0.0
    robot: str = "biped17"


PUSH_GAIT = GaitParameters(steps=10, length=0.1, duration=0.8, double_support=0.2, clearance=0.05)
"""The push application's walk: Talos's of the walking bar (examples/trials/walking-bar-talos.toml)."""
PUSH_STEP = 5
"""The push application pushes Talos in the middle of this single support (1 = the first)."""
PUSH_DELTA_V = (0.0, -0.45, 0.0)
"""... changing its CoM velocity by this much (m/s, to the right) over 0.05 s."""


def _push(mass: float, plan: WalkPlan) -> ModelErrors:
    time = float(plan.single_support_midpoints()[PUSH_STEP - 1] * plan.T)
    return ModelErrors(pushes=(Push.from_velocity(time=time, delta_v=PUSH_DELTA_V, mass=mass),))


_SETTINGS = {
    "payload": _Setting(
        GaitParameters(steps=10, length=0.06),
        lambda mass, plan: ModelErrors(payload=Payload(0.3 * mass, "torso", (-0.08, 0.0, 0.05))),
        feedback="zmp",
    ),
    "slope": _Setting(
        GaitParameters(steps=10, length=0.06),
        lambda mass, plan: ModelErrors(slope=Slope(math.radians(5.0), "up")),
        feedback="com",
    ),
    "swing-out": _Setting(
        GaitParameters(steps=6, length=0.06, width=0.08),
        lambda mass, plan: ModelErrors(sole_scale=1.15),
        feedback="com",
        swing_outward=0.01,
    ),
    "push": _Setting(PUSH_GAIT, _push, feedback=None, robot="talos"),
}


class ApplicationResult(NamedTuple):
    """An application's two runs, open loop and compensated, and the files written."""

    name: str
    trajectory: Trajectory
    """The walk replayed, with its plan columns."""
    errors: ModelErrors
    """The plant's errors, the same in both runs."""
    open_loop: Playback
    compensated: Playback
    files: tuple[Path, ...]
    no_animation: str | None = None
    """Why the push's runs were not animated (no offscreen OpenGL here), or None."""


def run_application(
    name: Application, output: str | Path, *, on_sample: Callable[[int, int], None] | None = None
) -> ApplicationResult:
    """Run application ``name`` (on biped17, the push on Talos), open loop and compensated on the
    same plant."""
    if name not in APPLICATIONS:
        raise InvalidParameter(f"unknown application {name!r}; choose one of {', '.join(APPLICATIONS)}")
    settings = _SETTINGS[name]
    out = Path(output)
    robot = load_robot(settings.robot)
    trajectory = generate_gait(robot, settings.gait).trajectory
    errors = settings.errors(sum(inertia.mass for inertia in robot.model.inertias), WalkPlan.of(trajectory))
    runs, no_animation = {}, None
    for arm in ("open-loop", "compensated"):
        walker = (
            WalkingCompensator(
                robot, trajectory, feedback=settings.feedback, swing_outward=settings.swing_outward
            )
            if arm == "compensated"
            else None
        )
        plant = MujocoPlant(robot, errors=errors)
        runs[arm] = play(robot, trajectory, JointPD(robot), plant=plant, walker=walker, on_sample=on_sample)
    with staged_folder(out, run=f"jacomp application {name}") as stage:  # all the files or none
        written = [runs[arm].log.write_csv(stage / f"{name}-{arm}.csv") for arm in runs]
        summary = {arm: run.summary() for arm, run in runs.items()}
        written.append(write_atomic(stage / f"{name}.json", json.dumps(summary, indent=2) + "\n"))
        if name == "push":
            written.append(_push_figure(robot, runs, trajectory, errors.pushes, stage / f"{name}.png"))
            try:  # an animation of each run, where offscreen rendering runs
                written += [
                    render_run(robot, r.log, stage / f"{name}-{arm}.gif", T=trajectory.T)
                    for arm, r in runs.items()
                ]
            except RenderingUnavailable as exc:
                no_animation = str(exc)
        else:
            written.append(_figure(name, runs, trajectory.plan, stage / f"{name}.png"))
    files = tuple(out / path.name for path in written)
    return ApplicationResult(
        name, trajectory, errors, runs["open-loop"], runs["compensated"], files, no_animation
    )


def _contact(run: Playback) -> ContactLog:
    """The floor contact of a run (the applications' plants have a floor, so it is logged)."""
    if run.log.contact is None:
        raise InvalidParameter("the run logged no floor contact")
    return run.log.contact


def _figure(
    name: str, runs: dict[str, Playback], plan: Mapping[str, NDArray[np.float64]], path: Path
) -> Path:
    figure = Figure(figsize=(9, 6.5), layout="constrained")
    top, middle, bottom = figure.subplots(3, 1, sharex=True)
    colours = {"open-loop": "tab:red", "compensated": "tab:blue"}
    for arm, run in runs.items():
        log, contact = run.log, _contact(run)
        t = log.t
        n = len(t)
        label = f"{arm}{' (fell)' if run.fell else ''}, on a sole edge {100 * run.edge_fraction:.0f} %"
        if name == "swing-out":
            top.plot(t, contact.feet_touch, color=colours[arm], label=label)
            top.set_ylabel("feet touch")
        else:
            error = contact.zmp[:, 0] - plan["plan_zmp_x"][:n]
            top.plot(t, 1e3 * error, color=colours[arm], lw=0.8, label=label)
            top.set_ylabel("ZMP - plan, x (mm)")
        middle.plot(t, 1e3 * contact.zmp_margin, color=colours[arm], lw=0.8)
        com = np.full((n, 3), np.nan) if log.com is None else log.com
        com = np.hypot(com[:, 0] - plan["plan_com_x"][:n], com[:, 1] - plan["plan_com_y"][:n])
        bottom.plot(t, 1e3 * com, color=colours[arm], lw=0.8)
    compensated = runs["compensated"].log
    if name != "swing-out" and compensated.walk is not None:
        offset = 1e3 * compensated.walk.offset[:, 0]
        bottom.plot(compensated.t, offset, color="k", ls="--", label="learnt CoM offset, x")
        bottom.legend(loc="upper left", fontsize=8)
    middle.set_ylabel("ZMP margin (mm)")
    bottom.set_ylabel("CoM - plan (mm)")
    bottom.set_xlabel("t (s)")
    top.legend(loc="upper left", fontsize=8)
    titles = {
        "payload": "biped17 with 30 % of its mass behind the torso, zmp law",
        "slope": "biped17 walking a flat-ground gait 5° uphill, com law (Sec. II)",
        "swing-out": "biped17, narrow stance, soles 15 % wider than modelled: swing leg 1 cm out (Sec. III)",
    }
    figure.suptitle(titles[name], fontsize=10)
    return save_figure(figure, path, dpi=110)


def _taken_footprints(
    robot: Robot, run: Playback, trajectory: Trajectory, side: str
) -> list[tuple[float, float, float]]:
    """The true sole poses (x, y, yaw) of ``side`` in the middle of each of its planned stances
    that the run reached."""
    contact = trajectory.plan[f"plan_{side}_contact"] > 0.5
    edges = np.flatnonzero(np.diff(np.r_[0, contact.astype(int), 0]))
    frame = robot.frame(f"{side}_sole")
    poses = []
    for start, end in zip(edges[::2], edges[1::2]):
        k = (start + end) // 2
        if k < len(run.log):
            placement = robot.frame_placement(run.log.configurations[k], frame)
            yaw = math.atan2(placement.rotation[1, 0], placement.rotation[0, 0])
            poses.append((float(placement.translation[0]), float(placement.translation[1]), yaw))
    return poses


def _push_figure(
    robot: Robot, runs: dict[str, Playback], trajectory: Trajectory, pushes: tuple[Push, ...], path: Path
) -> Path:
    """Top view (footprints planned and taken, the DCM of each run) above the DCM's lateral error
    and the step adjustment's offset of the swing sole over time (the pushes shaded)."""
    plan = WalkPlan.of(trajectory)
    figure = Figure(figsize=(10, 8.5), layout="constrained")
    top, middle, bottom = figure.subplots(3, 1, height_ratios=(1.4, 1, 1))
    colours = {"open-loop": "tab:red", "compensated": "tab:blue"}
    planned_dcm = plan.com[:, :2] + plan.com_velocity[:, :2] / plan.omega
    for side in SIDES:
        for pose in planned_footprints(trajectory, side):
            draw_footprint(top, robot, *pose, fill=False, ec="0.4", ls="--", lw=0.8)
    top.plot(*planned_dcm.T, color="k", lw=1.0, label="planned DCM")
    for arm, run in runs.items():
        log = run.log
        for side in SIDES:
            for pose in _taken_footprints(robot, run, trajectory, side):
                draw_footprint(top, robot, *pose, fc=colours[arm], alpha=0.25, ec=colours[arm], lw=0.8)
        com = log.com[:, :2] if log.com is not None else np.full((len(log), 2), np.nan)
        velocity = cast(NDArray[np.float64], np.gradient(com, plan.T, axis=0))  # one axis: one array
        dcm = com + velocity / plan.omega  # ξ = c + ċ/ω, the true state
        state = f"fell at {run.fall_time:.1f} s" if run.fall_time is not None else "walked on"
        top.plot(*dcm.T, color=colours[arm], lw=0.9, label=f"{arm}: DCM ({state})")
        middle.plot(
            log.t, 1e3 * (dcm[:, 1] - planned_dcm[: len(log), 1]), color=colours[arm], lw=0.9, label=arm
        )
    walk = runs["compensated"].log.walk
    if walk is not None:
        t = runs["compensated"].log.t
        bottom.plot(t, 1e3 * walk.swing_offset[:, 1], color="tab:blue", lw=0.9, label="lateral")
        bottom.plot(t, 1e3 * walk.swing_offset[:, 0], color="tab:cyan", lw=0.9, label="forward")
    for push in pushes:
        for ax in (middle, bottom):
            ax.axvspan(push.time, push.time + push.duration, color="0.8", zorder=0)
        k = min(round(push.time / plan.T), len(plan) - 1)
        direction = 0.15 * push.force[:2] / np.linalg.norm(push.force[:2])
        top.annotate(
            "push",
            xy=plan.com[k, :2] + direction,
            xytext=plan.com[k, :2],
            arrowprops={"arrowstyle": "->", "color": "k"},
            fontsize=8,
        )
    soles = plan.soles[:, :, :2].reshape(-1, 2)  # the view: the planned footprints and 0.25 m
    top.set_xlim(soles[:, 0].min() - 0.25, soles[:, 0].max() + 0.25)
    top.set_ylim(soles[:, 1].min() - 0.25, soles[:, 1].max() + 0.25)
    top.set_aspect("equal")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    top.set_title("footprints planned (dashed) and taken (filled), top view", fontsize=9)
    middle.set_ylabel("DCM - plan, y (mm)")
    middle.legend(loc="lower left", fontsize=8)
    bottom.set_ylabel("step adjustment:\nswing target - plan (mm)")
    bottom.set_xlabel("t (s)")
    bottom.legend(loc="lower left", fontsize=8)
    figure.suptitle(
        "Talos pushed sideways in mid single support: open loop against step adjustment", fontsize=10
    )
    return save_figure(figure, path, dpi=110)
