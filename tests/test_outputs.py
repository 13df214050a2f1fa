"""Nothing lost: atomic outputs, signals, a full disk, and no output over an input."""

import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from jacomp.cli import main

JACOMP = [sys.executable, "-m", "jacomp.cli"]


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    path = tmp_path_factory.mktemp("walk") / "walk.csv"
    assert main(["gait", "biped17", "--steps", "2", "--length", "0.04", "-o", str(path), "--no-plots"]) == 0
    return path


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_ends_with_one_line_and_leaves_the_old_file(tmp_path, walk, sig, code):
    target = tmp_path / "walk.csv"
    target.write_bytes(walk.read_bytes())
    before = target.read_bytes()
    process = subprocess.Popen(
        [*JACOMP, "gait", "biped17", "--steps", "12", "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # wait until the gait's progress shows (the handlers are installed before the command runs)
    line = process.stderr.readline()
    assert "gait" in line, line
    time.sleep(0.3)
    process.send_signal(sig)
    _, err = process.communicate(timeout=60)
    assert process.returncode == code
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("jacomp: ")
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["walk.csv"]  # no temporary left behind


def _write_with_a_small_disk(path: str) -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))  # Python ignores SIGXFSZ: EFBIG


@pytest.mark.slow
def test_a_full_disk_leaves_the_previous_file_intact(tmp_path, walk):
    target = tmp_path / "walk.npz"
    assert main(["gait", "biped17", "--steps", "2", "--length", "0.04", "-o", str(target), "--no-plots"]) == 0
    before = target.read_bytes()
    assert len(before) > 20_000
    process = subprocess.run(
        [*JACOMP, "gait", "biped17", "--steps", "3", "-o", str(target), "--no-plots"],
        capture_output=True,
        text=True,
        preexec_fn=lambda: _write_with_a_small_disk(str(target)),
        timeout=120,
    )
    assert process.returncode == 2
    assert "jacomp: error:" in process.stderr and "Traceback" not in process.stderr
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["walk.npz"]


@pytest.mark.slow
def test_no_output_overwrites_an_input(walk, capsys):
    before = walk.read_bytes()
    assert main(["play", "biped17", str(walk), "--log", str(walk)]) == 2
    assert "is the input" in capsys.readouterr().err
    assert (
        main(
            [
                "play",
                "biped17",
                str(walk),
                "--summary",
                str(Path(walk).parent / ".." / walk.parent.name / walk.name),
            ]
        )
        == 2
    )
    assert walk.read_bytes() == before


def test_a_run_writes_its_files_together_with_a_manifest(tmp_path):
    from jacomp.atomic import MANIFEST, staged_folder

    out = tmp_path / "out"
    with staged_folder(out, run="first") as stage:
        (stage / "a.csv").write_text("1")
        (stage / "a.png").write_text("2")
    with pytest.raises(RuntimeError), staged_folder(out, run="failed") as stage:
        (stage / "a.csv").write_text("new")
        raise RuntimeError("the run failed half way")
    assert (out / "a.csv").read_text() == "1"  # nothing of the failed run
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder left
    with staged_folder(out, run="second") as stage:
        (stage / "b.csv").write_text("3")
    import json

    files = json.loads((out / MANIFEST).read_text())["files"]
    assert {name: entry["run"] for name, entry in files.items()} == {
        "a.csv": "first",
        "a.png": "first",
        "b.csv": "second",
    }
