"""Playback of a precalculated trajectory in MuJoCo under joint PD control, optionally compensated."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .._validation import non_negative
from ..compensator import Compensator
from ..errors import InvalidParameter
from ..models.robot import Robot
from ..trajectory.files import Trajectory
from .loop import SimulationLog, simulate
from .pd import JointPD
from .plant import MujocoPlant
from .sensors import Sensors

if TYPE_CHECKING:
    from ..walking.compensator import WalkingCompensator

__all__ = ["EDGE", "FALL_HEIGHT_RATIO", "FALL_TILT", "SETTLE_TIME", "Playback", "check_settle", "play"]

FALL_HEIGHT_RATIO = 0.6
"""The robot has fallen when its base is lower than this fraction of its initial height above
the floor (along the floor's normal, so that walking down a slope is not a fall)..."""

FALL_TILT = math.radians(45.0)
"""... or its torso (the base if the description names no torso) is tilted more than this, rad."""

EDGE = 1e-3
"""A centre of pressure closer than this to the support polygon's edge (m) is on the edge."""

SETTLE_TIME = 1.0
"""Time, s, for which the servos hold a walk's first configuration before the walk starts
(`play`). A robot is placed in its planned posture, but under joint encoder offsets its servos
hold another one, and masses, a payload or a slope make it sag: without this the plant's errors
all strike in the first instant, a jolt that a robot standing before it walks never sees. Measured
on Talos with ±1° encoder offsets (100 paired plants, docs/walking.md): the jolt sets the robot
swaying sideways by 3 cm, and that sway, not the offsets themselves, is where two of the four
compensated walks fell (4/100 without settling, 2/100 after 1 s; open loop 33/100 either way)."""


class Playback(NamedTuple):
    """Outcome of a playback."""

    log: SimulationLog
    base_final: NDArray[np.float64] | None
    """Base position at the end, m (None for a fixed base)."""
    worst_zmp_margin: float
    """Smallest margin of the simulated ZMP (centre of pressure) in the soles' polygon, m, from
    the first contact on (-inf if a sample had no sole on the ground; NaN without a floor)."""
    median_zmp_margin: float
    """Median of that margin, m."""
    edge_fraction: float
    """Fraction of the samples with the centre of pressure within 1 mm of a sole edge (the foot
    rolls on an edge or a corner)."""
    fell: bool
    simulated: float
    """Simulated time, s."""
    wall: float
    """Wall-clock time, s."""
    fall_time: float | None = None
    """Time of the fall, s (None if the robot stayed up)."""
    settle: float = 0.0
    """Time the servos held the first configuration before the walk, s (`SETTLE_TIME`)."""
    com_error_max: float = math.nan
    """Largest horizontal distance between the plant's true CoM and the plan's CoM at the sample
    each command followed (`jacomp.sim.loop.WalkLog.plan_sample`), m (NaN without a plan)."""
    base_error_final: float = math.nan
    """Horizontal distance between the final base position and the planned one, m."""

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time (inf if the wall time is 0)."""
        return self.simulated / self.wall if self.wall > 0 else float("inf")

    def summary(self) -> dict[str, float | bool | None]:
        """The figures of the run as a JSON-ready dict (m, s; NaN becomes None)."""
        figures = {
            "fell": self.fell,
            "fall_time": self.fall_time,
            "worst_zmp_margin": self.worst_zmp_margin,
            "median_zmp_margin": self.median_zmp_margin,
            "edge_fraction": self.edge_fraction,
            "com_error_max": self.com_error_max,
            "base_error_final": self.base_error_final,
            "simulated": self.simulated,
            "settle": self.settle,
            "real_time_factor": self.real_time_factor,
        }
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in figures.items()}


class _FallDetector:
    """Base below `FALL_HEIGHT_RATIO` of its start height, or torso tilted beyond `FALL_TILT`."""

    def __init__(self, robot: Robot, plant: MujocoPlant) -> None:
        self._normal = plant.floor_rotation[:, 2]  # heights are along the floor's normal
        self.floor = FALL_HEIGHT_RATIO * self._height(plant)
        frame = robot.frames.get("torso", robot.frames.get("base"))
        self._torso = frame if frame in plant.site_names else None
        self._cos_limit = math.cos(FALL_TILT)

    def _height(self, plant: MujocoPlant) -> float:
        return float(self._normal @ plant.data.qpos[:3])  # free joint first in qpos

    def __call__(self, plant: MujocoPlant) -> bool:
        if self._height(plant) < self.floor:
            return True
        if self._torso is None:
            return False
        up = plant.site_placement(self._torso).rotation[2, 2]  # cos of the tilt of its z axis
        return bool(up < self._cos_limit)


def check_settle(settle: float, *, T: float) -> float:
    """``settle`` (s) for a walk of sample period ``T`` (s): 0, or at least T."""
    settle = non_negative(settle, "settle (s)")
    if 0.0 < settle < T:
        raise InvalidParameter(
            f"settle = {settle:g} s is shorter than the walk's sample period T = {T:g} s: "
            "give 0 (no settling) or at least T"
        )
    return settle


def play(
    robot: Robot,
    trajectory: Trajectory,
    pd: JointPD,
    *,
    plant: MujocoPlant | None = None,
    compensator: Compensator | None = None,
    walker: WalkingCompensator | None = None,
    sensors: Sensors | None = None,
    before_step: Callable[[int], None] | None = None,
    on_sample: Callable[[int, int], None] | None = None,
    settle: float = SETTLE_TIME,
) -> Playback:
    """Replay ``trajectory`` (at its own period) from its first configuration, at rest.

    The robot starts on the plant's floor (`MujocoPlant.place`: on a slope it stands on the
    slope), and its servos hold the first configuration for ``settle`` s (0, or at least one
    sample period) before the walk starts, open loop whatever the controller: the walk starts
    from where the plant's errors let the robot stand (`SETTLE_TIME`). The plant's clock runs
    from -``settle`` to 0 meanwhile, so pushes and the log are timed from the start of the walk.
    Stops early when it falls (`FALL_HEIGHT_RATIO`, `FALL_TILT`); the standing phase at the end
    of a generated walk is part of the replay, so a robot still falling when the steps end is
    counted as fallen. ``walker`` (a `jacomp.walking.WalkingCompensator`) compensates
    the walk from ``sensors`` (see `jacomp.sim.simulate`).
    """
    trajectory = trajectory.for_robot(robot)
    settle = check_settle(settle, T=trajectory.T)
    plant = plant if plant is not None else MujocoPlant(robot)
    start = trajectory.configurations(robot)[0]
    plant.place(start)
    fallen = _FallDetector(robot, plant) if robot.floating_base else None
    if settle > 0.0:  # on a clock that reaches 0 when the walk starts: no push is due before
        plant.restart_clock(-settle)
        simulate(plant, pd, None, q_t=trajectory.q[0], duration=settle, T=trajectory.T)
        plant.restart_clock()
    begin = time.perf_counter()
    log = simulate(
        plant,
        pd,
        compensator,
        q_t=trajectory.q,
        v_t=trajectory.velocities(),
        duration=len(trajectory) * trajectory.T,
        contacts=plant.has_floor,
        before_step=before_step,
        stop=fallen,
        on_sample=on_sample,
        walker=walker,
        sensors=sensors,
        T=trajectory.T,
    )
    wall = time.perf_counter() - begin
    q, _ = plant.state()
    if log.contact is not None:
        touching = np.flatnonzero(log.contact.force > 0.0)  # the soles start exactly at z = 0
        margin = log.contact.zmp_margin[touching[0] :] if touching.size else np.array([-np.inf])
    else:
        margin = np.array([np.nan])
    fell = fallen is not None and fallen(plant)
    com_error, base_error = math.nan, math.nan
    if log.com is not None:
        done = len(log)
        if {"plan_com_x", "plan_com_y"} <= set(trajectory.plan):
            planned = np.column_stack([trajectory.plan["plan_com_x"], trajectory.plan["plan_com_y"]])
            # against the plan's sample each command followed (ahead once a walker caught up)
            followed = np.arange(done) if log.walk is None else log.walk.plan_sample.astype(int)
            com_error = float(np.linalg.norm(log.com[:, :2] - planned[followed], axis=1).max())
        if trajectory.base is not None:
            base_error = float(np.linalg.norm(q[:2] - trajectory.base[done - 1, :2]))
    return Playback(
        log=log,
        base_final=q[:3].copy() if robot.floating_base else None,
        worst_zmp_margin=float(np.min(margin)),
        median_zmp_margin=float(np.median(margin)),
        edge_fraction=float(np.mean(margin < EDGE)),
        fell=fell,
        simulated=float(len(log) * trajectory.T),
        wall=wall,
        fall_time=float(log.t[-1] + trajectory.T) if fell else None,  # seen after the sample
        com_error_max=com_error,
        base_error_final=base_error,
        settle=settle,
    )
