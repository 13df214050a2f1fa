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


def test_the_files_a_command_reads_are_inputs_no_output_overwrites(tmp_path, walk, capsys):
    from jacomp.models.description import _data_dir

    urdf = tmp_path / "biped17.urdf"
    urdf.write_bytes((_data_dir() / "biped17.urdf").read_bytes())
    description = tmp_path / "b.toml"
    description.write_text((_data_dir() / "biped17.toml").read_text().replace('"biped17.urdf"', f'"{urdf}"'))
    before = urdf.read_bytes()
    assert main(["play", str(description), str(walk), "--log", str(urdf)]) == 2
    assert "is the input" in (err := capsys.readouterr().err) and "file of the robot description" in err
    assert urdf.read_bytes() == before
    report = tmp_path / "rep"
    report.mkdir()
    series = report / "series.csv"
    series.write_bytes(walk.read_bytes())
    assert main(["analyze", "biped17", str(series), "--k", "0", "-o", str(report)]) == 2
    assert "holds the input" in capsys.readouterr().err


def test_a_write_protected_output_and_a_folder_in_its_place_are_refused_first(tmp_path, walk, capsys):
    target = tmp_path / "w.csv"
    target.write_bytes(walk.read_bytes())
    target.chmod(0o444)
    assert main(["db", "select", "--length", "0.04", "-o", str(target)]) == 2
    assert f"write-protected (no write permission): {target}" in capsys.readouterr().err
    assert target.read_bytes() == walk.read_bytes()
    (tmp_path / "g_joints.png").mkdir()
    start = time.perf_counter()
    assert main(["gait", "biped17", "--steps", "1", "-o", str(tmp_path / "g.csv")]) == 2
    assert "g_joints.png" in capsys.readouterr().err
    assert time.perf_counter() - start < 5  # refused before the walk is generated
    assert not (tmp_path / "g.csv").exists()


def test_a_failing_write_names_the_output_not_a_temporary_file(tmp_path):
    from jacomp.atomic import replacing, staged_files

    folder = tmp_path / "out"
    folder.mkdir()
    with pytest.raises(OSError) as info, staged_files([folder / "a.csv", folder / "b.json"]) as stage:
        stage[folder / "a.csv"].write_text("a")
        (folder / "b.json").mkdir()  # the second target becomes a folder: the move fails
        stage[folder / "b.json"].write_text("b")
    assert ".jacomp-staging" not in str(info.value.filename)
    assert not (folder / "a.csv").exists()  # nothing of the failed run
    assert [p.name for p in folder.iterdir()] == ["b.json"]
    with pytest.raises(OSError) as info, replacing(tmp_path / "missing" / "x.csv") as temporary:
        temporary.write_text("x")
    assert info.value.filename == str(tmp_path / "missing" / "x.csv")


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_while_jacomp_starts_ends_with_one_line(tmp_path, sig, code):
    process = subprocess.Popen(
        [sys.executable, "-m", "jacomp_cli", "gait", "biped17", "-o", str(tmp_path / "w.csv")],
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(0.3)  # in the imports (or, on a fast machine, just after: the same outcome)
    process.send_signal(sig)
    _, err = process.communicate(timeout=120)
    assert process.returncode == code
    assert "Traceback" not in err and "Error" not in err
    assert not list(tmp_path.iterdir())
