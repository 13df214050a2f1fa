"""Tests that attack: property-based fuzzing of the readers and the command line (Hypothesis).

Whatever the input, the readers either return a valid object or raise their own error class,
and the command line ends with an exit code and at most one line on stderr, never a traceback.
"""

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import jacomp as jc
from jacomp.cli import main
from jacomp.models import load_urdf_string
from jacomp.models.description import _data_dir
from jacomp.trajectory.files import Trajectory, read_trajectory, write_trajectory

FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def good_csv(tmp_path_factory):
    rng = np.random.default_rng(1)
    trajectory = Trajectory(
        t=np.arange(6) * 0.004,
        joint_names=("a", "b"),
        q=rng.standard_normal((6, 2)),
        plan={"plan_support": np.zeros(6)},
        metadata={"period": "0.004"},
    )
    return write_trajectory(trajectory, tmp_path_factory.mktemp("fuzz") / "good.csv").read_text()


def _mutate(text: str, data) -> str:
    """Delete, insert or replace a few characters anywhere."""
    chars = list(text)
    for _ in range(data.draw(st.integers(1, 4))):
        position = data.draw(st.integers(0, max(len(chars) - 1, 0)))
        action = data.draw(st.sampled_from(["delete", "insert", "replace"]))
        piece = data.draw(st.sampled_from([",", "\n", "#", "nan", "inf", "-", "1e400", "x", " ", "0", "."]))
        if action == "delete" and chars:
            del chars[position]
        elif action == "insert":
            chars[position:position] = list(piece)
        elif chars:
            chars[position] = piece
    return "".join(chars)


@FUZZ
@given(data=st.data())
def test_trajectory_reader_raises_only_its_error(tmp_path, good_csv, data):
    path = tmp_path / "fuzz.csv"
    path.write_text(_mutate(good_csv, data))
    try:
        trajectory = read_trajectory(path)
    except jc.TrajectoryFormatError as exc:
        assert str(exc).startswith(str(path))  # names the file (and line, column)
        return
    assert np.isfinite(trajectory.q).all() and (np.diff(trajectory.t) > 0).all()


URDF = (_data_dir() / "scara4.urdf").read_text()


@FUZZ
@given(data=st.data())
def test_urdf_reader_raises_only_its_error(data):
    text = _mutate(URDF, data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            robot = load_urdf_string(text)
        except jc.RobotModelError:
            return
    assert robot.n_joints >= 1
    assert all(inertia.mass >= 0 for inertia in robot.model.inertias)


DESCRIPTION = (
    (_data_dir() / "biped17.toml")
    .read_text()
    .replace('urdf = "biped17.urdf"', f'urdf = "{_data_dir() / "biped17.urdf"}"')
)


@FUZZ
@given(data=st.data())
def test_description_reader_raises_only_its_error(tmp_path, data):
    text = _mutate(DESCRIPTION, data)
    path = tmp_path / "robot.toml"
    path.write_text(text)
    try:
        robot = jc.load_robot(path)
    except jc.RobotModelError:
        return
    assert robot.floating_base in (True, False)


NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["", "x", "1e309", "-0", "0x10", "1_000", "nan", "--", "5e-324"]),
    st.text(max_size=6),
)


@pytest.mark.slow
@FUZZ
@given(
    option=st.sampled_from(["--gamma-p", "--gamma-d", "--kp", "--kd", "--T", "--k", "--mass-scale"]),
    value=NUMBERS,
)
def test_cli_options_end_with_an_exit_code_and_one_line(tmp_path, capsys, option, value):
    code = main(["scara", "foot-out", "--duration", "0.02", "-o", str(tmp_path), f"{option}={value}"])
    err = capsys.readouterr().err
    assert code in (0, 1, 2)
    assert "Traceback" not in err
    if code == 2:
        assert err.startswith("jacomp: error:") and err.count("\n") == 1


@pytest.mark.slow
@FUZZ
@given(value=NUMBERS)
def test_check_and_gait_options(tmp_path, capsys, value):
    for argv in (
        ["gait", "biped17", "--steps", "1", "--length", value, "-o", str(tmp_path / "w.csv"), "--no-plots"],
        ["db", "select", "--length", value],
    ):
        code = main(argv)
        err = capsys.readouterr().err
        assert code in (0, 1, 2) and "Traceback" not in err
        if code == 2:
            assert err.startswith("jacomp: error:") and err.count("\n") == 1


def test_no_traceback_across_the_commands(tmp_path, capsys):
    """Every command with nonsense arguments: one line, exit code 2."""
    missing = str(tmp_path / "missing.csv")
    for argv in (
        ["play", "biped17", missing],
        ["check", "biped17", missing],
        ["analyze", "talos", missing],
        ["stability", "nobot"],
        ["trials", str(tmp_path / "missing.toml"), "-o", str(tmp_path / "out")],
        ["onset", "biped17", missing],
        ["gait", "scara4", "-o", str(tmp_path / "w.csv")],
        ["db", "list", str(tmp_path)],
        ["application", "stairs"],
        ["nonsense"],
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("jacomp: error:") and err.count("\n") == 1 and "Traceback" not in err, (
            argv,
            err,
        )
    assert not Path(tmp_path / "w.csv").exists()
