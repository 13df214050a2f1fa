import numpy as np
import pytest

from jacomp.sim import MujocoPlant
from jacomp.sim.render import RenderingUnavailable, render_gif


def test_rendering_without_a_usable_backend_says_what_to_install(scara, tmp_path, monkeypatch):
    from mujoco.rendering.classic import gl_context

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr(gl_context, "_MUJOCO_GL", "glfw")
    with pytest.raises(RenderingUnavailable, match="MUJOCO_GL=osmesa"):
        render_gif(MujocoPlant(scara), np.tile(scara.q0, (3, 1)), tmp_path / "a.gif", T=0.04)
    assert not (tmp_path / "a.gif").exists()


@pytest.mark.slow
def test_render_gif_frames(talos, tmp_path):
    plant = MujocoPlant(talos)
    frames = np.tile(talos.q0, (8, 1))
    frames[:, 2] += np.linspace(0.0, 0.3, 8)  # the robot rises: every frame differs
    try:
        path = render_gif(plant, frames, tmp_path / "t.gif", T=0.04, fps=12.5)
    except RenderingUnavailable as exc:
        pytest.skip(str(exc))
    from PIL import Image

    with Image.open(path) as image:
        assert image.n_frames == 4 and image.size == (360, 270)  # every 2nd sample at 12.5 fps
