"""The demo's walk as a library pipeline (jacomp.experiments.demo), without the command line."""

import pytest

from jacomp.experiments.demo import DEMO_GAIT, demo_walk


@pytest.mark.slow
def test_demo_walk_checks_replays_and_writes_the_walk(tmp_path):
    stages = []

    def progress(name):
        stages.append(name)
        return None

    walk = demo_walk(tmp_path, progress=progress)
    assert walk.passed and walk.check.passed and not walk.playback.fell
    names = {path.name for path in walk.files}
    assert {"biped17-walk.csv", "biped17-walk_footprints.png", "biped17-walk-playback.csv"} <= names
    assert ("biped17-walk.gif" in names) == (walk.no_animation is None)
    assert all(path.parent == tmp_path and path.is_file() for path in walk.files)
    assert stages[:2] == ["gait", "playback"] and DEMO_GAIT.steps == 10
