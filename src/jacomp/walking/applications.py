"""The applications of Sec. II on a walking robot, open loop against compensated, as figures.

- ``payload``: a load the model lacks (30 % of biped17's mass behind its torso). The ``zmp`` law
  learns the CoM offset that brings the measured ZMP back onto the plan.
- ``slope``: a flat-ground gait walked 5° uphill. The ``com`` law shifts the CoM forward uphill,
  as Sec. II proposes, so that less of the step database has to be precalculated.
- ``swing-out``: a narrow-stance gait (feet 8 cm apart) on a plant whose soles are 15 % wider
  than the model's (pads): open loop, the swing foot strikes the stance foot; the compensator
  moves the swing leg outward (Sec. III) by 1 cm.

Each writes ``<name>.png``, ``<name>-open-loop.csv``, ``<name>-compensated.csv`` and
``<name>.json`` (both summaries) into a folder.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Literal, NamedTuple, get_args

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..atomic import save_figure, staged_folder, write_atomic
from ..errors import InvalidParameter
from ..models import load_robot
from ..sim import JointPD, ModelErrors, MujocoPlant, Payload, Slope
from ..sim.loop import ContactLog
from ..sim.playback import Playback, play
from ..trajectory.footsteps import GaitParameters
from ..trajectory.gait import generate_gait
from .compensator import WalkingCompensator
from .feedback import Feedback

__all__ = ["APPLICATIONS", "Application", "ApplicationResult", "run_application"]

Application = Literal["payload", "slope", "swing-out"]
"""The applications of Sec. II on a walking robot."""
APPLICATIONS: tuple[str, ...] = get_args(Application)
"""Every `Application`."""


class _Setting(NamedTuple):
    gait: GaitParameters
    errors: Callable[[float], ModelErrors]
    """The plant's errors for the robot's total mass (kg)."""
    feedback: Feedback
    swing_outward: float = 0.0


_SETTINGS = {
    "payload": _Setting(
        GaitParameters(steps=10, length=0.06),
        lambda mass: ModelErrors(payload=Payload(0.3 * mass, "torso", (-0.08, 0.0, 0.05))),
        feedback="zmp",
    ),
    "slope": _Setting(
        GaitParameters(steps=10, length=0.06),
        lambda mass: ModelErrors(slope=Slope(math.radians(5.0), "up")),
        feedback="com",
    ),
    "swing-out": _Setting(
        GaitParameters(steps=6, length=0.06, width=0.08),
        lambda mass: ModelErrors(sole_scale=1.15),
        feedback="com",
        swing_outward=0.01,
    ),
}


class ApplicationResult(NamedTuple):
    """An application's two runs, open loop and compensated, and the files written."""

    name: str
    open_loop: Playback
    compensated: Playback
    files: tuple[Path, ...]


def run_application(
    name: Application, output: str | Path, *, on_sample: Callable[[int, int], None] | None = None
) -> ApplicationResult:
    """Run application ``name`` on biped17, open loop and compensated on the same plant."""
    if name not in APPLICATIONS:
        raise InvalidParameter(f"unknown application {name!r}; choose one of {', '.join(APPLICATIONS)}")
    settings = _SETTINGS[name]
    out = Path(output)
    robot = load_robot("biped17")
    trajectory = generate_gait(robot, settings.gait).trajectory
    errors = settings.errors(sum(inertia.mass for inertia in robot.model.inertias))
    runs = {}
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
        written.append(_figure(name, runs, trajectory.plan, stage / f"{name}.png"))
    files = tuple(out / path.name for path in written)
    return ApplicationResult(name, runs["open-loop"], runs["compensated"], files)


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
