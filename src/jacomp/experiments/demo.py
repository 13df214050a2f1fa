"""The demo's walk: a precalculated 10-step walk of biped17, checked, replayed in MuJoCo, written.

`demo_walk` is the pipeline behind ``jacomp demo`` after the Scara experiments: a gait of ten
6 cm steps (`jacomp.trajectory.gait.generate_gait`), its check with the multibody ZMP, its
playback under joint PD, and the files of the walk written together into one folder.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..atomic import staged_folder
from ..models import load_robot
from ..sim import JointPD
from ..sim.playback import Playback, play
from ..sim.render import RenderingUnavailable, render_run
from ..trajectory.check import CheckReport, check_trajectory
from ..trajectory.figures import plot_footprints, plot_joints
from ..trajectory.files import write_trajectory
from ..trajectory.footsteps import GaitParameters
from ..trajectory.gait import generate_gait

__all__ = ["DEMO_GAIT", "DemoWalk", "demo_walk"]

DEMO_GAIT = GaitParameters(steps=10, length=0.06)
"""The demo's walk: ten steps of 6 cm (the other parameters are `GaitParameters`' defaults)."""

Progress = Callable[[str], Callable[[int, int], None] | None]
"""Makes the progress callback ``(k, n)`` of a named stage (gait, playback, rendering)."""


class DemoWalk(NamedTuple):
    """What the demo's walk produced."""

    check: CheckReport
    """The walk's check (plan reproduction, contacts, multibody ZMP)."""
    playback: Playback
    """Its replay in MuJoCo under joint PD."""
    files: tuple[Path, ...]
    """The files written into the output folder."""
    no_animation: str | None
    """Why no GIF was rendered (no offscreen OpenGL here), or None."""

    @property
    def passed(self) -> bool:
        """The check passed and the robot stayed up."""
        return self.check.passed and not self.playback.fell


def demo_walk(out: str | Path, *, progress: Progress | None = None) -> DemoWalk:
    """Generate, check and replay the demo's walk of biped17 and write its files into ``out``:
    the trajectory (CSV), footprints and joints (PNG), the playback log (CSV) and, where
    offscreen rendering runs, an animation (GIF)."""
    bar = progress if progress is not None else (lambda name: None)
    out = Path(out)
    robot = load_robot("biped17")
    gait = generate_gait(robot, DEMO_GAIT, on_progress=bar("gait"))
    report = check_trajectory(robot, gait.trajectory)
    zmp = np.column_stack([report.series["zmp_x"], report.series["zmp_y"]])
    result = play(robot, gait.trajectory, JointPD(robot), on_sample=bar("playback"))
    no_animation = None
    with staged_folder(out, run="jacomp demo: biped17 walk") as stage:  # the walk's files together
        title = f"biped17: {DEMO_GAIT.steps} steps of {DEMO_GAIT.length * 100:g} cm"
        written = [
            write_trajectory(gait.trajectory, stage / "biped17-walk.csv"),
            plot_footprints(robot, gait.trajectory, stage / "biped17-walk_footprints.png", zmp=zmp),
            plot_joints(gait.trajectory, stage / "biped17-walk_joints.png", title=title),
            result.log.write_csv(stage / "biped17-walk-playback.csv"),
        ]
        gif, T = stage / "biped17-walk.gif", gait.trajectory.T
        try:
            written.append(render_run(robot, result.log, gif, T=T, on_frame=bar("rendering")))
        except RenderingUnavailable as exc:
            no_animation = str(exc)
    return DemoWalk(report, result, tuple(out / path.name for path in written), no_animation)
