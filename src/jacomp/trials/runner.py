"""One trial: the campaign's walk replayed by one controller on one drawn plant.

The robot, the walk and the nominal plant facts are built once per process (`prepare` is
cached), so that a Dask worker pays for them once, not once per trial.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from ..errors import ConfigError, InvalidParameter, JacompError, TrajectoryFormatError
from ..models import Robot, load_robot
from ..sim import JointPD, MujocoPlant
from ..sim.playback import check_settle, play
from ..sim.sensors import Sensors
from ..trajectory.database import open_database
from ..trajectory.files import Trajectory, read_trajectory
from ..trajectory.gait import generate_gait
from ..walking import StateEstimator, WalkingCompensator, WalkPlan
from ._toml import is_number
from .config import Campaign, Walk
from .distributions import Choice, Fixed
from .levels import ErrorLevel, Nominal, PlantDraw, draw_plant
from .results import TrialRecord, TrialTask

__all__ = ["Setup", "check_campaign", "draw_task", "prepare", "run_trial"]


class Setup(NamedTuple):
    """What every trial of a campaign shares."""

    robot: Robot
    trajectory: Trajectory
    nominal: Nominal


@functools.lru_cache(maxsize=4)
def prepare(robot_name: str, walk: Walk) -> Setup:
    """Load the robot and its walk (cached per process)."""
    robot = load_robot(robot_name)
    if not robot.floating_base:
        raise InvalidParameter(f"{robot.name} has a fixed base: campaigns are for walking robots")
    if walk.gait is not None:
        trajectory = generate_gait(robot, walk.gait).trajectory
    elif walk.file is not None:
        trajectory = read_trajectory(walk.file, robot=robot)
    elif walk.database is not None and walk.entry is not None:
        trajectory = open_database(walk.database).load(walk.entry, robot=robot)
    else:
        raise InvalidParameter(f"{walk}: give a gait, a file, or a database and its entry")
    plant = MujocoPlant(robot)
    bodies = {plant.model.body(b).name: float(plant.model.body_mass[b]) for b in range(1, plant.model.nbody)}
    has_plan = "plan_support" in trajectory.plan
    midpoints = WalkPlan.of(trajectory).single_support_midpoints() if has_plan else np.zeros(0, np.intp)
    nominal = Nominal(bodies, robot.joint_names, sum(bodies.values()), midpoints, trajectory.T)
    return Setup(robot, trajectory, nominal)


def draw_task(campaign: Campaign, task: TrialTask, nominal: Nominal) -> PlantDraw:
    """The plant of ``task``: it depends on the level (or margin size) and the trial, not the controller."""
    if task.kind == "trial":
        level, group = campaign.level(task.level), f"level:{task.level}"
    elif campaign.margins is not None and task.size is not None:
        level, group = campaign.margins.level(task.size), "margins"
    else:
        raise InvalidParameter(f"{task}: a margin step needs the campaign's [margins] and a size")
    return draw_plant(level, nominal, seed=campaign.seed, group=group, index=task.trial)


def run_trial(campaign: Campaign, task: TrialTask) -> TrialRecord:
    """Simulate ``task``: JointPD on the drawn plant, open loop or with a `WalkingCompensator`."""
    setup = prepare(campaign.robot, campaign.walk)
    draw = draw_task(campaign, task, setup.nominal)
    controller = campaign.controller(task.controller)
    plant = MujocoPlant(setup.robot, errors=draw.errors)
    walker, sensors = None, None
    if controller.kind == "compensated":
        walker = WalkingCompensator(
            setup.robot,
            setup.trajectory,
            feedback=controller.feedback,
            gains=controller.feedback_gains(setup.robot),
            stepping=controller.stepping,
            backend=controller.backend,
            estimator=StateEstimator(setup.robot, stance=controller.estimator),
        )
        sensors = Sensors(plant, T=setup.trajectory.T, model=draw.sensors, seed=draw.noise_seed)
    try:
        playback = play(
            setup.robot,
            setup.trajectory,
            JointPD(setup.robot),
            plant=plant,
            walker=walker,
            sensors=sensors,
            settle=campaign.settle,
        )
    except JacompError as exc:  # the controller gave up mid-walk: a robot that stops falls
        given_up: dict[str, object] = {"fell": True, "settle": campaign.settle}
        return TrialRecord(task, draw.parameters, given_up, error=f"{type(exc).__name__}: {exc}")
    summary = playback.summary()
    del summary["real_time_factor"]  # a property of the machine, not of the trial
    return TrialRecord(task, draw.parameters, summary)


def check_campaign(campaign: Campaign) -> Setup:
    """Fail before the first trial: build the walk and the first plant of every level."""
    path = str(campaign.source)
    try:
        setup = prepare(campaign.robot, campaign.walk)
        if any(c.kind == "compensated" for c in campaign.controllers):
            WalkPlan.of(setup.trajectory)  # the compensator needs the plan columns
    except TrajectoryFormatError as exc:
        raise ConfigError(path, "walk", str(exc)) from None
    except JacompError as exc:
        raise ConfigError(path, "robot", str(exc)) from None
    try:
        check_settle(campaign.settle, T=setup.trajectory.T)
    except InvalidParameter as exc:
        raise ConfigError(path, "settle", str(exc)) from None
    for controller in campaign.controllers:  # the campaign's gains over the robot's
        try:
            controller.feedback_gains(setup.robot)
        except JacompError as exc:
            raise ConfigError(path, f"controllers[{controller.name}].gains", str(exc)) from None
    checks: list[tuple[str, ErrorLevel, TrialTask]] = [
        (f"levels[{level.name}]", level, TrialTask("trial", level.name, 0, "")) for level in campaign.levels
    ]
    if campaign.margins is not None:
        m = campaign.margins
        checks += [
            ("margins", m.level(size), TrialTask("margin", m.disturbance, 0, "", 0, size))
            for size in (m.low, m.high)
        ]
    for key, level, task in checks:
        try:
            _check_bounds(level, setup.nominal)
            draw = draw_task(campaign, task, setup.nominal)
            Sensors(MujocoPlant(setup.robot, errors=draw.errors), T=setup.nominal.T, model=draw.sensors)
        except JacompError as exc:
            raise ConfigError(path, key, str(exc)) from None
    return setup


def _check_bounds(level: ErrorLevel, nominal: Nominal) -> None:
    """What only the walk can tell: push steps that exist, delays in whole samples."""
    if level.push is not None and level.push.step is not None:
        count = len(nominal.single_supports)
        if level.push.step.bounds[1] > count:
            raise InvalidParameter(
                f"push.step goes up to {level.push.step.bounds[1]:g}; the walk has {count} single supports"
            )
    delay = level.sensors.get("delay")
    if delay is not None:
        values = (
            delay.options if isinstance(delay, Choice) else (delay.value,) if isinstance(delay, Fixed) else ()
        )
        if not values or any(
            not is_number(v) or abs(v / nominal.T - round(v / nominal.T)) > 1e-6 for v in values
        ):
            raise InvalidParameter(
                f"sensors.delay must be a whole number of samples of T = {nominal.T} s "
                "(a value or a choice of them)"
            )
