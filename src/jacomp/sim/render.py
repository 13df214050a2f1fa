"""Offscreen rendering of a simulation to an animated GIF (MuJoCo's renderer, OSMesa without a GPU)."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..atomic import replacing
from ..errors import JacompError
from ..models.robot import Robot
from .loop import SimulationLog
from .plant import MujocoPlant

if TYPE_CHECKING:  # MuJoCo is imported when rendering: it picks its OpenGL backend then
    import mujoco

__all__ = ["RenderingUnavailable", "render_gif", "render_run"]


class RenderingUnavailable(JacompError):
    """Offscreen rendering cannot run here (no OpenGL: no GPU driver and no OSMesa)."""


def _renderer(plant: MujocoPlant, height: int, width: int) -> mujoco.Renderer:
    import mujoco
    from mujoco.rendering.classic import gl_context

    backend = getattr(gl_context, "_MUJOCO_GL", "")  # what MuJoCo read when it was imported
    if (
        sys.platform.startswith("linux")
        and not os.environ.get("DISPLAY")
        and backend not in ("osmesa", "egl")
    ):
        raise RenderingUnavailable(
            f"no display and MuJoCo's OpenGL backend is {backend or 'glfw'!r}: set MUJOCO_GL=osmesa "
            "(Debian's libosmesa6) or egl before MuJoCo is first imported"
        )
    try:
        return mujoco.Renderer(plant.model, height, width)
    except Exception as exc:  # MuJoCo raises FatalError, ImportError or OSError by platform
        raise RenderingUnavailable(
            f"offscreen rendering is not available with MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r} "
            f"({type(exc).__name__}: {exc}); without a GPU install Debian's libosmesa6 "
            "(apt-get install libosmesa6) and set MUJOCO_GL=osmesa before Python starts"
        ) from None


def render_gif(
    plant: MujocoPlant,
    configurations: ArrayLike,
    path: str | Path,
    *,
    fps: float = 12.5,
    T: float,
    size: tuple[int, int] = (360, 270),
    on_frame: Callable[[int, int], None] | None = None,
) -> Path:
    """Render configurations (N, nq), sampled every ``T`` s, as a GIF at ``fps``.

    The camera tracks the robot's base from the front-left; ``size`` is (width, height).
    """
    import mujoco
    from PIL import Image

    configurations = np.asarray(configurations, dtype=float)
    stride = max(1, round(1.0 / (fps * T)))
    frames_q = configurations[::stride]
    width, height = size
    renderer = _renderer(plant, height, width)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    camera.trackbodyid = 1
    camera.distance = 4.0 * plant.robot.com(plant.robot.q0)[2] + 0.5
    camera.azimuth, camera.elevation = 150.0, -15.0
    options = mujoco.MjvOption()
    images = []
    try:
        for i, q in enumerate(frames_q):
            plant.set_state(q, np.zeros(plant.robot.nv))
            renderer.update_scene(plant.data, camera, options)
            images.append(Image.fromarray(renderer.render()))
            if on_frame is not None:
                on_frame(i + 1, len(frames_q))
    finally:
        renderer.close()
    path = Path(path)
    duration_ms = round(1000.0 * stride * T)
    with replacing(path) as temporary:
        images[0].save(
            temporary,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=duration_ms,
            loop=0,
            optimize=True,
        )
    return path


def render_run(
    robot: Robot,
    log: SimulationLog,
    path: str | Path,
    *,
    T: float,
    on_frame: Callable[[int, int], None] | None = None,
) -> Path:
    """The animation (GIF) of a run of ``robot``: its logged configurations, ``T`` s per
    sample; `RenderingUnavailable` where offscreen rendering cannot run."""
    return render_gif(MujocoPlant(robot), log.configurations, path, T=T, on_frame=on_frame)
