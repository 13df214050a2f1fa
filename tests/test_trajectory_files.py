import io
import re
import warnings
import zipfile

import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc
from jacomp.trajectory import files
from jacomp.trajectory.files import (
    BASE_COLUMNS,
    JointLimitWarning,
    Tolerance,
    Trajectory,
    read_trajectory,
    write_trajectory,
)

SCARA_JOINTS = ("stance_ankle", "stance_hip", "swing_hip", "swing_ankle")
HEADER = "t," + ",".join(SCARA_JOINTS)


def write(tmp_path, text, name="traj.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def rows(n=4, period=0.004, start=0):
    """CSV rows of a small scara trajectory at lines start+1..."""
    return "".join(f"{k * period!r},0.1,0.2,0.3,{0.01 * k!r}\n" for k in range(start, start + n))


def error_at(path, *, line=None, column=None, match=None, **kwargs):
    """Read ``path`` expecting a TrajectoryFormatError at this line and column."""
    with pytest.raises(jc.TrajectoryFormatError) as info:
        read_trajectory(path, **kwargs)
    error = info.value
    assert error.path == str(path)
    assert error.line == line, str(error)
    assert error.column == column, str(error)
    message = str(error)
    assert message.startswith(str(path) + (f", line {line}" if line is not None else ""))
    if column is not None:
        assert f"column {column!r}" in message
    if match is not None:
        assert re.search(match, message), message
    return message


def random_trajectory(rng, robot=None, *, n_samples=25, with_base=True):
    names = robot.joint_names if robot is not None else ("a", "b", "c")
    t = 0.25 + 0.001 * np.arange(n_samples)
    q = rng.standard_normal((n_samples, len(names)))
    q[0, :3] = [0.1, 1.0 / 3.0, -0.0]  # awkward floats must survive too
    q[1, :3] = [5e-324, 1e-300, 2.0**52 + 1]
    base = None
    if with_base:
        quaternions = rng.standard_normal((n_samples, 4))
        quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
        base = np.hstack([rng.standard_normal((n_samples, 3)), quaternions])
    return Trajectory(
        t=t,
        joint_names=names,
        q=q,
        base=base,
        plan={"plan_com_x": rng.standard_normal(n_samples), "plan_support": np.arange(n_samples) % 2.0},
        metadata={
            "robot": "test",
            "period": "0.001",
            "generator": "rng",
            "my_key": "kept: as is",
            "empty": "",
        },
    )


def assert_identical(a, b):
    def same(x, y):
        assert x.dtype == y.dtype == np.float64 and x.shape == y.shape
        assert x.tobytes() == y.tobytes()  # bit for bit, -0.0 included

    same(a.t, b.t)
    same(a.q, b.q)
    assert a.joint_names == b.joint_names
    assert (a.base is None) == (b.base is None)
    if a.base is not None:
        same(a.base, b.base)
    assert list(a.plan) == list(b.plan)
    for name in a.plan:
        same(a.plan[name], b.plan[name])
    assert list(a.metadata.items()) == list(b.metadata.items())


# --- round trips ------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
@pytest.mark.parametrize("with_base", [True, False])
def test_round_trip_is_exact(tmp_path, rng, suffix, with_base):
    trajectory = random_trajectory(rng, with_base=with_base)
    path = write_trajectory(trajectory, tmp_path / f"x{suffix}")
    assert path == tmp_path / f"x{suffix}"
    back = read_trajectory(path)
    assert_identical(trajectory, back)
    assert np.array_equal(back.q, trajectory.q)


def test_round_trip_across_formats(tmp_path, rng):
    trajectory = random_trajectory(rng)
    via_npz = read_trajectory(write_trajectory(trajectory, tmp_path / "a.npz"))
    via_csv = read_trajectory(write_trajectory(via_npz, tmp_path / "b.csv"))
    assert_identical(trajectory, via_csv)


def test_round_trip_with_a_robot_keeps_its_order(tmp_path, rng, talos):
    trajectory = random_trajectory(rng, talos)
    q = np.clip(
        trajectory.q,
        *(talos.model.lowerPositionLimit[talos.idx_q], talos.model.upperPositionLimit[talos.idx_q]),
    )
    trajectory = Trajectory(t=trajectory.t, joint_names=talos.joint_names, q=q, base=trajectory.base)
    for suffix in (".csv", ".npz"):
        assert_identical(
            trajectory, read_trajectory(write_trajectory(trajectory, tmp_path / f"x{suffix}"), robot=talos)
        )


def test_written_csv_layout(tmp_path, rng):
    trajectory = random_trajectory(rng)
    lines = write_trajectory(trajectory, tmp_path / "x.csv").read_text().splitlines()
    assert lines[:6] == [
        "# jacomp trajectory v1",
        "# robot: test",
        "# period: 0.001",
        "# generator: rng",
        "# my_key: kept: as is",
        "# empty:",
    ]
    assert lines[6] == f"# samples: {len(trajectory)}"
    assert re.fullmatch(r"# sha256: [0-9a-f]{64}", lines[7])
    assert lines[8] == "t,a,b,c," + ",".join(BASE_COLUMNS) + ",plan_com_x,plan_support"
    assert lines[9].startswith("0.25,0.1,0.3333333333333333,-0.0,")
    assert len(lines) == 9 + len(trajectory)


def test_a_cut_or_edited_csv_is_refused_and_one_without_integrity_lines_is_read(tmp_path, rng):
    trajectory = random_trajectory(rng)
    text = write_trajectory(trajectory, tmp_path / "x.csv").read_text()
    lines = text.splitlines()
    cut = tmp_path / "cut.csv"
    cut.write_text("\n".join(lines[:-3]) + "\n")  # head -n: cut at a row boundary
    with pytest.raises(jc.TrajectoryFormatError, match=rf"says {len(trajectory)} samples but the file has"):
        read_trajectory(cut)
    edited = tmp_path / "edited.csv"
    edited.write_text(text.replace(lines[9], lines[9].replace("0.25,", "0.2500001,", 1)))
    with pytest.raises(jc.TrajectoryFormatError, match="sha256"):
        read_trajectory(edited)
    other = tmp_path / "other.csv"
    other.write_text(
        "\n".join(line for line in lines if not line.startswith(("# samples", "# sha256"))) + "\n"
    )
    back = read_trajectory(other)
    assert np.array_equal(back.q, trajectory.q) and dict(back.metadata) == dict(trajectory.metadata)
    with pytest.raises(jc.InvalidParameter, match="written by jacomp itself"):
        Trajectory(
            t=trajectory.t, joint_names=trajectory.joint_names, q=trajectory.q, metadata={"sha256": "0"}
        )


@pytest.mark.parametrize("name", ["x.txt", "x", "x.csv.gz"])
def test_unsupported_suffix(tmp_path, rng, name):
    with pytest.raises(jc.TrajectoryFormatError, match=r"use \.csv or \.npz"):
        write_trajectory(random_trajectory(rng), tmp_path / name)
    assert not (tmp_path / name).exists()
    (tmp_path / name).write_text(HEADER + "\n" + rows())
    with pytest.raises(jc.TrajectoryFormatError, match="unsupported file type"):
        read_trajectory(tmp_path / name)


def test_write_needs_a_trajectory(tmp_path):
    with pytest.raises(jc.InvalidParameter):
        write_trajectory({"t": [0, 1]}, tmp_path / "x.csv")


# --- metadata and comments --------------------------------------------------------------------


def test_metadata_keys_are_read_and_free_comments_ignored(tmp_path):
    path = write(
        tmp_path,
        "# jacomp trajectory v1\n# robot: biped17\n# period: 0.004\n# generated by a planner, see notes\n"
        "#unknown.key-2 :  some value \n\n" + HEADER + "\n" + rows(),
    )
    trajectory = read_trajectory(path)
    assert trajectory.metadata == {"robot": "biped17", "period": "0.004", "unknown.key-2": "some value"}
    assert trajectory.T == pytest.approx(0.004)
    assert set(files.METADATA_KEYS) >= {"robot", "period"}


def test_format_line_is_optional_but_its_version_is_checked(tmp_path):
    assert len(read_trajectory(write(tmp_path, HEADER + "\n" + rows()))) == 4
    path = write(tmp_path, "# robot: x\n# jacomp trajectory v2\n" + HEADER + "\n" + rows())
    error_at(path, line=2, match="unsupported format version v2")


def test_duplicate_metadata_key(tmp_path):
    path = write(tmp_path, "# robot: a\n# period: 0.004\n# robot: b\n" + HEADER + "\n" + rows())
    error_at(path, line=3, match="'robot' repeats line 1")


@pytest.mark.parametrize("value", ["abc", "-0.004", "0", "nan", "4 ms"])
def test_invalid_stated_period(tmp_path, value):
    path = write(tmp_path, f"# jacomp trajectory v1\n# period: {value}\n" + HEADER + "\n" + rows())
    error_at(path, line=2, match="positive number of seconds")


def test_comment_after_the_header(tmp_path):
    path = write(tmp_path, HEADER + "\n" + rows(2) + "# late\n" + rows(2, start=2))
    error_at(path, line=4, match="only before the header")


def test_line_numbers_count_comments_blank_lines_and_crlf(tmp_path):
    text = (
        "\ufeff# jacomp trajectory v1\n\n# robot: scara4\n"
        + HEADER
        + "\n"
        + rows(3)
        + "\n0.012,0.1,x,0.3,0.4\n"
    )
    path = tmp_path / "crlf.csv"
    path.write_bytes(text.replace("\n", "\r\n").encode())  # with a byte-order mark, as some editors write
    # lines: 1 format, 2 blank, 3 robot, 4 header, 5-7 rows, 8 blank, 9 bad row
    error_at(path, line=9, column="stance_hip", match="expected a number, got 'x'")
    good = tmp_path / "good.csv"
    good.write_bytes(text.replace("x", "0.2").replace("\n", "\r\n").encode())
    trajectory = read_trajectory(good)
    assert trajectory.metadata == {"robot": "scara4"} and len(trajectory) == 4


# --- header -----------------------------------------------------------------------------------


def test_empty_file_and_comments_only(tmp_path):
    error_at(write(tmp_path, ""), match="the file is empty")
    error_at(write(tmp_path, "\n\n  \n"), match="the file is empty")
    error_at(write(tmp_path, "# jacomp trajectory v1\n# robot: x\n"), match="no header row")


def test_header_only_and_a_single_sample(tmp_path):
    error_at(write(tmp_path, "# robot: x\n" + HEADER + "\n"), line=2, match="no samples")
    error_at(write(tmp_path, HEADER + "\n" + rows(1)), line=2, match="at least two")


def test_first_column_must_be_time(tmp_path):
    path = write(tmp_path, "# robot: x\ntime," + ",".join(SCARA_JOINTS) + "\n" + rows())
    error_at(path, line=2, column="time", match="first column must be 't'")


def test_duplicate_column(tmp_path):
    path = write(tmp_path, "# robot: x\n" + HEADER + ",stance_hip\n" + rows())
    error_at(
        path, line=2, column="stance_hip", match=r"duplicate column 'stance_hip' \(header cells 3 and 6\)"
    )


def test_empty_header_cell(tmp_path):
    path = write(tmp_path, "t,a,,b\n0,1,2,3\n0.1,1,2,3\n")
    error_at(path, line=1, match="header cell 3 is empty")


def test_no_joint_columns(tmp_path):
    path = write(tmp_path, "t,plan_com_x\n0,1\n1,2\n")
    error_at(path, line=1, match="no joint columns")


def test_invalid_plan_and_joint_names(tmp_path):
    error_at(
        write(tmp_path, "t,a,plan_com x\n0,1,2\n1,1,2\n"), line=1, column="plan_com x", match="plan column"
    )
    error_at(write(tmp_path, 't,"a"\n0,1\n1,1\n'), line=1, column='"a"', match="double quotes")


def test_joint_names_must_match_the_model(tmp_path, scara):
    path = write(
        tmp_path,
        "# robot: x\nt,swing_ankle,stance_hip,knee,swing_hip,elbow\n" + "0,0,0,0,0,0\n0.1,0,0,0,0,0\n",
    )
    message = error_at(path, line=2, column="knee", robot=scara)
    assert "missing ['stance_ankle'], unknown ['knee', 'elbow']" in message
    assert "scara4 has the joints " + ", ".join(SCARA_JOINTS) in message
    only_missing = write(tmp_path, "t,stance_ankle,stance_hip\n0,0,0\n0.1,0,0\n")
    message = error_at(only_missing, line=1, column=None, robot=scara)
    assert "missing ['swing_hip', 'swing_ankle'], unknown []" in message


def test_joint_order_follows_the_robot(tmp_path, scara):
    path = write(tmp_path, "t,swing_ankle,stance_hip,stance_ankle,swing_hip\n0,4,2,1,3\n0.004,8,6,5,7\n")
    free = read_trajectory(path)
    assert free.joint_names == ("swing_ankle", "stance_hip", "stance_ankle", "swing_hip")
    ordered = read_trajectory(path, robot=scara, limits="ignore")
    assert ordered.joint_names == SCARA_JOINTS
    np.testing.assert_array_equal(ordered.q, [[1, 2, 3, 4], [5, 6, 7, 8]])


# --- rows and cells ---------------------------------------------------------------------------


def test_ragged_rows(tmp_path):
    short = write(tmp_path, HEADER + "\n" + rows(2) + "0.008,0.1,0.2\n")
    error_at(short, line=4, column="swing_hip", match=r"expected 5 cells as in the header \(line 1\), got 3")
    long = write(tmp_path, "# a: b\n" + HEADER + "\n" + rows(2) + "0.008,0.1,0.2,0.3,0.4,\n")
    error_at(long, line=5, column=None, match="expected 5 cells as in the header \\(line 2\\), got 6")


@pytest.mark.parametrize(
    ("cell", "match"),
    [("abc", "expected a number, got 'abc'"), ("", "an empty cell"), ("0.1.2", "got '0.1.2'")],
)
def test_non_numeric_cell(tmp_path, cell, match):
    path = write(
        tmp_path, "# jacomp trajectory v1\n" + HEADER + "\n" + rows(2) + f"0.008,0.1,0.2,{cell},0.4\n"
    )
    error_at(path, line=5, column="swing_hip", match=match)


@pytest.mark.parametrize("cell", ["nan", "NaN", "inf", "-Infinity", "1e999"])
def test_non_finite_cell(tmp_path, cell):
    path = write(tmp_path, HEADER + "\n" + rows(1) + f"0.004,0.1,0.2,0.3,{cell}\n" + rows(2, start=2))
    error_at(path, line=3, column="swing_ankle", match="not finite")


def test_non_finite_time(tmp_path):
    path = write(tmp_path, HEADER + "\n" + rows(2) + "nan,0.1,0.2,0.3,0.4\n")
    error_at(path, line=4, column="t", match="not finite")


# --- time -------------------------------------------------------------------------------------


@pytest.mark.parametrize("t3", ["0.004", "0.002"])
def test_time_must_increase_strictly(tmp_path, t3):
    path = write(tmp_path, "# x: y\n" + HEADER + "\n" + rows(2) + f"{t3},0.1,0.2,0.3,0.4\n")
    error_at(path, line=5, column="t", match=f"time {t3} s does not follow the previous sample's 0.004 s")


def test_non_uniform_step_names_its_line(tmp_path):
    text = HEADER + "\n" + rows(5) + "0.024,0,0,0,0\n" + "0.028,0,0,0,0\n"  # 0.016 -> 0.024 skips one
    error_at(
        write(tmp_path, text), line=7, column="t", match="time step 0.008 s differs from the sample period"
    )


def test_stated_period_must_match(tmp_path):
    path = write(tmp_path, "# jacomp trajectory v1\n# period: 0.001\n" + HEADER + "\n" + rows(3))
    error_at(path, line=5, column="t", match=r"differs from the stated period \(line 2\), 0.001 s")
    ok = write(tmp_path, "# period: 0.004\n" + HEADER + "\n" + rows(3))
    assert read_trajectory(ok).T == pytest.approx(0.004)


def test_period_tolerance(tmp_path):
    # 1/300 s written with 5 decimals: steps jitter by ~3e-3 relative
    text = HEADER + "\n" + "".join(f"{k / 300:.5f},0,0,0,0\n" for k in range(10))
    path = write(tmp_path, text)
    error_at(path, line=4, column="t", match="uniformly spaced")
    trajectory = read_trajectory(path, tolerance=Tolerance(T=1e-2))
    assert trajectory.T == pytest.approx(1 / 300, rel=1e-4)
    jitter = HEADER + "\n" + "".join(f"{k * 0.004 * (1 + 1e-9 * (-1) ** k)!r},0,0,0,0\n" for k in range(10))
    assert len(read_trajectory(write(tmp_path, jitter))) == 10  # within the default 1e-6


def test_tolerance_and_limits_are_validated(tmp_path):
    path = write(tmp_path, HEADER + "\n" + rows())
    with pytest.raises(jc.InvalidParameter):
        Tolerance(T=-1.0)
    with pytest.raises(jc.InvalidParameter, match="limits must be one of"):
        read_trajectory(path, limits="strict")
    with pytest.raises(jc.InvalidParameter):
        read_trajectory(path, tolerance=1e-3)


# --- joint limits -----------------------------------------------------------------------------


def limit_file(tmp_path, scara):
    upper = float(scara.model.upperPositionLimit[scara.idx_q[2]])  # swing_hip, 6.2832
    text = "# robot: scara4\n" + HEADER + "\n" + rows(3) + f"0.012,0.1,0.2,{upper + 0.5!r},0.3\n"
    text += "0.016,-7.0,0.2,7.0,0.3\n"
    return write(tmp_path, text), upper


def test_limits_error_names_sample_joint_value_and_limit(tmp_path, scara):
    path, upper = limit_file(tmp_path, scara)
    message = error_at(path, line=6, column="swing_hip", robot=scara)
    assert (
        f"joint 'swing_hip' = {upper + 0.5!r} rad is above its upper limit {upper!r} rad in scara4" in message
    )
    assert "3 values outside the limits in all, joints stance_ankle, swing_hip" in message


def test_limits_warn_keeps_the_data(tmp_path, scara):
    path, upper = limit_file(tmp_path, scara)
    with pytest.warns(
        JointLimitWarning, match=r"line 6, column 'swing_hip'.*above its upper limit"
    ) as record:
        trajectory = read_trajectory(path, robot=scara, limits="warn")
    assert len(record) == 1 and issubclass(JointLimitWarning, UserWarning)
    assert record[0].filename == __file__  # points at the caller
    assert trajectory.q[3, 2] == upper + 0.5 and trajectory.q[4, 0] == -7.0


def test_limits_ignore_and_without_a_robot(tmp_path, scara):
    path, _ = limit_file(tmp_path, scara)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert read_trajectory(path, robot=scara, limits="ignore").q[4, 2] == 7.0
        assert read_trajectory(path).q[4, 2] == 7.0  # no model, no limits


def test_lower_limit_and_slack(tmp_path, scara):
    lower = float(scara.model.lowerPositionLimit[scara.idx_q[0]])
    path = write(
        tmp_path, HEADER + "\n" + rows(2) + f"0.008,{lower - 1e-9!r},0,0,0\n" + f"0.012,{lower!r},0,0,0\n"
    )
    error_at(path, line=4, column="stance_ankle", robot=scara, match="below its lower limit")
    assert len(read_trajectory(path, robot=scara, tolerance=Tolerance(limit=1e-6))) == 4


# --- base pose --------------------------------------------------------------------------------


def base_text(robot, *, n=3, quaternion="0,0,0,1", period=0.004):
    header = "t," + ",".join(robot.joint_names) + "," + ",".join(BASE_COLUMNS) + ",plan_zmp_y"
    joints = ",".join(repr(v) for v in robot.q0[robot.idx_q].tolist())
    body = "".join(f"{k * period!r},{joints},0.1,{0.01 * k!r},1.0,{quaternion},0.5\n" for k in range(n))
    return header + "\n" + body


def test_fixed_base_robot_refuses_base_columns(tmp_path, scara):
    path = write(tmp_path, "# robot: scara4\n" + base_text(scara))
    error_at(path, line=2, column="base_x", robot=scara, match="scara4 has a fixed base")
    assert read_trajectory(path).base.shape == (3, 7)  # fine without a model


def test_incomplete_base_columns(tmp_path):
    path = write(tmp_path, "t,a,base_x,base_y,base_z,base_qw\n0,0,0,0,0,1\n1,0,0,0,0,1\n")
    error_at(path, line=1, match="incomplete base pose: has base_x, base_y, base_z, base_qw but not base_qx")


def test_base_quaternion_is_normalised_within_tolerance(tmp_path, scara):
    s = 0.5 * (1 + 1e-8)
    trajectory = read_trajectory(write(tmp_path, base_text(scara, quaternion=f"{s},{s},{s},{s}")))
    np.testing.assert_allclose(np.linalg.norm(trajectory.base[:, 3:], axis=1), 1.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(trajectory.base[:, 3:], 0.5, atol=1e-15)
    bad = write(tmp_path, "# a: b\n" + base_text(scara, n=3, quaternion="0,0,0.1,1"))
    error_at(bad, line=3, column="base_qx", match="norm 1.00498756")
    loose = read_trajectory(bad, tolerance=Tolerance(quaternion=0.01))
    np.testing.assert_allclose(np.linalg.norm(loose.base[:, 3:], axis=1), 1.0)


def test_unit_quaternions_are_kept_bit_for_bit(tmp_path, rng):
    # normalising again would change the last bits of about a third of these
    quaternions = rng.standard_normal((1000, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    base = np.hstack([np.zeros((1000, 3)), quaternions])
    trajectory = Trajectory(t=0.001 * np.arange(1000), joint_names=("a",), q=np.zeros((1000, 1)), base=base)
    assert trajectory.base.tobytes() == base.tobytes()
    for suffix in (".csv", ".npz"):
        back = read_trajectory(write_trajectory(trajectory, tmp_path / f"q{suffix}"))
        assert back.base.tobytes() == base.tobytes()


def test_talos_without_base_columns_takes_the_base_of_q0(tmp_path, talos):
    rng = np.random.default_rng(3)
    names = list(talos.joint_names)
    rng.shuffle(names)
    q_joints = talos.q0[talos.idx_q]
    value = dict(zip(talos.joint_names, q_joints.tolist()))
    text = "# robot: talos\nt," + ",".join(names) + "\n"
    text += "".join(f"{k * 0.004!r}," + ",".join(repr(value[n]) for n in names) + "\n" for k in range(4))
    trajectory = read_trajectory(write(tmp_path, text), robot=talos)
    assert trajectory.base is None and trajectory.joint_names == talos.joint_names
    np.testing.assert_array_equal(trajectory.q, np.tile(q_joints, (4, 1)))
    configurations = trajectory.configurations(talos)
    assert configurations.shape == (4, talos.nq)
    np.testing.assert_array_equal(configurations, np.tile(talos.q0, (4, 1)))


def test_talos_with_base_columns(tmp_path, talos):
    trajectory = read_trajectory(write(tmp_path, base_text(talos, n=5)), robot=talos)
    assert trajectory.base.shape == (5, 7)
    np.testing.assert_array_equal(trajectory.plan["plan_zmp_y"], 0.5)
    configurations = trajectory.configurations(talos)
    np.testing.assert_array_equal(configurations[:, :7], trajectory.base)
    np.testing.assert_array_equal(configurations[:, 7:], np.tile(talos.q0[7:], (5, 1)))
    assert configurations[4, 1] == 0.04 and configurations[4, 2] == 1.0
    for q in configurations:  # valid Pinocchio configurations
        assert pin.isNormalized(talos.model, q)


# --- NPZ --------------------------------------------------------------------------------------


def save_npz(tmp_path, **arrays):
    path = tmp_path / "x.npz"
    np.savez(path, **arrays)
    return path


def npz_arrays(n=4):
    return {
        "t": 0.004 * np.arange(n),
        "joint_names": np.array(SCARA_JOINTS),
        "q": np.zeros((n, 4)),
    }


def test_npz_from_another_tool(tmp_path, scara):
    trajectory = read_trajectory(save_npz(tmp_path, **npz_arrays(), plan_com_x=np.ones(4)), robot=scara)
    assert trajectory.joint_names == SCARA_JOINTS and list(trajectory.plan) == ["plan_com_x"]
    assert trajectory.metadata == {}


def test_npz_errors(tmp_path, scara):
    arrays = npz_arrays()
    for missing in ("t", "q", "joint_names"):
        broken = {k: v for k, v in arrays.items() if k != missing}
        error_at(save_npz(tmp_path, **broken), match=f"missing the array '{missing}'")
    error_at(
        save_npz(tmp_path, **{**arrays, "q": np.zeros((4, 3))}), column="q", match=r"expected shape \(4, 4\)"
    )
    error_at(save_npz(tmp_path, **arrays, extra=np.zeros(4)), match="unexpected arrays \\['extra'\\]")
    error_at(
        save_npz(tmp_path, **{**arrays, "q": np.zeros((4, 4), dtype=complex)}),
        column="q",
        match="real numbers",
    )
    error_at(save_npz(tmp_path, **arrays, base=np.zeros((4, 6))), column="base", match=r"\(4, 7\)")
    error_at(save_npz(tmp_path, **{**arrays, "format": np.array("jacomp trajectory v9")}), match="v9")
    error_at(
        save_npz(tmp_path, **arrays, metadata=np.array([["a b", "c"]])), column="metadata", match="key 'a b'"
    )
    q = np.zeros((4, 4))
    q[2, 1] = np.nan
    error_at(
        save_npz(tmp_path, **{**arrays, "q": q}), column="stance_hip", match="sample 2: nan is not finite"
    )
    t = arrays["t"].copy()
    t[3] = t[2]
    error_at(save_npz(tmp_path, **{**arrays, "t": t}), column="t", match="sample 3: time .* must increase")
    wrong = np.array(["stance_ankle", "stance_hip", "swing_hip", "knee"])
    error_at(
        save_npz(tmp_path, **{**arrays, "joint_names": wrong}), column="knee", robot=scara, match="unknown"
    )
    limit = np.zeros((4, 4))
    limit[1, 3] = 9.0
    error_at(
        save_npz(tmp_path, **{**arrays, "q": limit}),
        column="swing_ankle",
        robot=scara,
        match="sample 1: joint",
    )
    (tmp_path / "junk.npz").write_text("not a zip")
    error_at(tmp_path / "junk.npz", match="cannot read the file as NPZ")


def test_missing_file(tmp_path):
    error_at(tmp_path / "nothing.csv", match="cannot read the file")


# --- in memory --------------------------------------------------------------------------------


def test_constructor_validates(rng):
    t, q = 0.004 * np.arange(3), np.zeros((3, 2))
    ok = Trajectory(t=t, joint_names=["a", "b"], q=q.tolist())
    assert ok.joint_names == ("a", "b") and ok.q.dtype == np.float64 and len(ok) == 3
    with pytest.raises(ValueError, match="read-only"):
        ok.q[0, 0] = 1.0
    cases = [
        (dict(q=np.zeros((3, 3))), jc.ShapeMismatch),
        (dict(t=[0.0]), jc.ShapeMismatch),
        (dict(t=[0.0, 0.2, 0.1]), jc.InvalidParameter),
        (dict(q=np.full((3, 2), np.nan)), jc.NonFiniteValue),
        (dict(joint_names=("a", "a")), jc.InvalidParameter),
        (dict(joint_names=("a", "base_x")), jc.InvalidParameter),
        (dict(joint_names=("a", "plan_b")), jc.InvalidParameter),
        (dict(joint_names=("a", "b,c")), jc.InvalidParameter),
        (dict(joint_names="ab"), jc.InvalidParameter),
        (dict(base=np.zeros((3, 7))), jc.InvalidParameter),  # zero quaternion
        (dict(base=np.zeros((2, 7))), jc.ShapeMismatch),
        (dict(plan={"com_x": np.zeros(3)}), jc.InvalidParameter),
        (dict(plan={"plan_com_x": np.zeros(2)}), jc.ShapeMismatch),
        (dict(metadata={"note": "two\nlines"}), jc.InvalidParameter),
        (dict(metadata={"bad key": "x"}), jc.InvalidParameter),
        (dict(metadata={"period": "fast"}), jc.InvalidParameter),
    ]
    for change, error in cases:
        with pytest.raises(error):
            Trajectory(**{"t": t, "joint_names": ("a", "b"), "q": q, **change})
    with pytest.raises(TypeError):
        Trajectory(t, ("a", "b"), q)  # keyword-only


def test_velocities_of_polynomials():
    t = 0.5 + 0.01 * np.arange(50)
    h = 0.01
    quadratic = Trajectory(t=t, joint_names=("a", "b"), q=np.column_stack([3 * t**2 - t + 2, -2 * t]))
    np.testing.assert_allclose(
        quadratic.velocities(), np.column_stack([6 * t - 1, np.full(50, -2.0)]), atol=1e-10
    )
    cubic = Trajectory(t=t, joint_names=("a",), q=(t**3)[:, None]).velocities()[:, 0]
    # central difference of t^3: 3 t^2 + h^2 exactly; second-order one-sided ends: 3 t^2 - 2 h^2
    np.testing.assert_allclose(cubic[1:-1], 3 * t[1:-1] ** 2 + h**2, atol=1e-10)
    np.testing.assert_allclose(cubic[[0, -1]], 3 * t[[0, -1]] ** 2 - 2 * h**2, atol=1e-10)
    two = Trajectory(t=[0.0, 0.5], joint_names=("a",), q=[[1.0], [2.0]]).velocities()
    np.testing.assert_allclose(two, [[2.0], [2.0]])


def test_period_duration_len():
    trajectory = Trajectory(t=1.0 + 0.004 * np.arange(251), joint_names=("a",), q=np.zeros((251, 1)))
    assert len(trajectory) == 251
    assert trajectory.duration == pytest.approx(1.0)
    assert trajectory.T == pytest.approx(0.004)
    assert "N=251" in repr(trajectory)


def test_for_robot_reorders_and_checks(scara, talos):
    t = 0.004 * np.arange(3)
    q = np.arange(12.0).reshape(3, 4)
    reversed_names = SCARA_JOINTS[::-1]
    trajectory = Trajectory(t=t, joint_names=reversed_names, q=q, plan={"plan_x": t})
    ordered = trajectory.for_robot(scara)
    assert ordered.joint_names == SCARA_JOINTS
    np.testing.assert_array_equal(ordered.q, q[:, ::-1])
    np.testing.assert_array_equal(ordered.plan["plan_x"], t)
    assert ordered.for_robot(scara) is ordered
    np.testing.assert_array_equal(trajectory.configurations(scara), q[:, ::-1])
    with pytest.raises(jc.TrajectoryFormatError, match=r"missing .*unknown"):
        trajectory.for_robot(talos)
    with_base = Trajectory(t=t, joint_names=SCARA_JOINTS, q=q, base=np.tile([0, 0, 0, 0, 0, 0, 1.0], (3, 1)))
    with pytest.raises(jc.TrajectoryFormatError, match="fixed base"):
        with_base.configurations(scara)


# --- resampling -------------------------------------------------------------------------------


def test_resampling_a_linear_trajectory_is_exact():
    t = 0.001 * np.arange(1001)
    q = np.column_stack([2.0 * t - 0.3, -0.5 * t])
    base = np.column_stack([t, 2 * t, np.ones_like(t), np.tile([0, 0, 0, 1.0], (1001, 1))])
    trajectory = Trajectory(
        t=t,
        joint_names=("a", "b"),
        q=q,
        base=base,
        plan={"plan_com_x": 3 * t},
        metadata={"period": "0.001", "robot": "r"},
    )
    for period in (0.004, 0.0025, 0.0007):
        resampled = trajectory.resample(period)
        new_t = resampled.t
        assert resampled.T == pytest.approx(period)
        assert new_t[0] == 0.0 and 1.0 - period < new_t[-1] <= 1.0 + 1e-12
        np.testing.assert_allclose(
            resampled.q, np.column_stack([2.0 * new_t - 0.3, -0.5 * new_t]), atol=1e-12
        )
        np.testing.assert_allclose(
            resampled.base[:, :3], np.column_stack([new_t, 2 * new_t, np.ones_like(new_t)]), atol=1e-12
        )
        np.testing.assert_allclose(resampled.plan["plan_com_x"], 3 * new_t, atol=1e-12)
        assert resampled.metadata == {"period": repr(period), "robot": "r"}
    assert len(trajectory.resample(0.004)) == 251
    assert trajectory.resample(0.004).duration == pytest.approx(1.0)


def test_resampling_a_sine():
    t = 0.001 * np.arange(2001)
    omega = 2 * np.pi * 1.5
    trajectory = Trajectory(t=t, joint_names=("a",), q=np.sin(omega * t)[:, None])
    to_4ms = trajectory.resample(0.004)  # every 4th sample: exact
    assert len(to_4ms) == 501 and to_4ms.T == pytest.approx(0.004)
    np.testing.assert_allclose(to_4ms.q[:, 0], np.sin(omega * to_4ms.t), atol=1e-12)
    to_3_3ms = trajectory.resample(0.0033)  # between samples: linear interpolation error <= h^2/8 max|q''|
    bound = 0.001**2 / 8 * omega**2
    error = np.abs(to_3_3ms.q[:, 0] - np.sin(omega * to_3_3ms.t))
    assert error.max() <= bound * 1.001
    assert error.max() > bound / 10  # really interpolated, not sampled


def test_resampling_the_base_quaternion_by_slerp(rng):
    t = 0.01 * np.arange(11)
    angle = 1.2 * t  # rotation about z at 1.2 rad/s
    quaternions = np.column_stack([np.zeros_like(t), np.zeros_like(t), np.sin(angle / 2), np.cos(angle / 2)])
    quaternions[5] *= -1  # the same rotation: slerp takes the short way
    base = np.hstack([np.zeros((11, 3)), quaternions])
    trajectory = Trajectory(t=t, joint_names=("a",), q=np.zeros((11, 1)), base=base)
    resampled = trajectory.resample(0.0037)
    np.testing.assert_allclose(np.linalg.norm(resampled.base[:, 3:], axis=1), 1.0, atol=1e-15)
    expected_angle = 1.2 * resampled.t
    alignment = np.abs(
        np.sum(
            resampled.base[:, 3:]
            * np.column_stack(
                [
                    np.zeros_like(expected_angle),
                    np.zeros_like(expected_angle),
                    np.sin(expected_angle / 2),
                    np.cos(expected_angle / 2),
                ]
            ),
            axis=1,
        )
    )
    np.testing.assert_allclose(alignment, 1.0, atol=1e-12)  # slerp is exact for a constant rate
    random = rng.standard_normal((11, 4))
    random /= np.linalg.norm(random, axis=1, keepdims=True)
    noisy = Trajectory(
        t=t, joint_names=("a",), q=np.zeros((11, 1)), base=np.hstack([np.zeros((11, 3)), random])
    )
    np.testing.assert_allclose(np.linalg.norm(noisy.resample(0.001).base[:, 3:], axis=1), 1.0, atol=1e-15)


@pytest.mark.parametrize("period", [0.0, -0.004, float("nan"), 2.0])
def test_resampling_refuses_bad_periods(period):
    trajectory = Trajectory(t=[0.0, 0.5, 1.0], joint_names=("a",), q=np.zeros((3, 1)))
    with pytest.raises(jc.InvalidParameter):
        trajectory.resample(period)


def test_resampled_trajectories_round_trip(tmp_path, rng):
    resampled = random_trajectory(rng).resample(0.0023)
    for suffix in (".csv", ".npz"):
        assert_identical(resampled, read_trajectory(write_trajectory(resampled, tmp_path / f"r{suffix}")))


def test_all_lists_existing_names():
    assert len(files.__all__) == len(set(files.__all__))
    for name in files.__all__:
        assert hasattr(files, name)


def test_resample_keeps_discrete_plan_columns_discrete():
    t = np.arange(6) * 0.004
    q = np.zeros((6, 1))
    plan = {"plan_support": np.array([0.0, 0.0, 1.0, 1.0, 0.0, 0.0]), "plan_com_x": np.arange(6) * 1.0}
    coarse = Trajectory(t=t, joint_names=("j",), q=q, plan=plan).resample(0.006)
    assert set(np.unique(coarse.plan["plan_support"])) <= {0.0, 1.0}
    np.testing.assert_allclose(coarse.plan["plan_com_x"], [0.0, 1.5, 3.0, 4.5])


def test_plan_codes_are_checked(tmp_path):
    text = (
        "t,"
        + ",".join(SCARA_JOINTS)
        + ",plan_support\n"
        + "".join(f"{k * 0.004!r},0.1,0.2,0.3,0.0,{7 if k == 2 else 0}\n" for k in range(4))
    )
    error_at(write(tmp_path, text), line=4, column="plan_support", match="expected 0 \\(left\\) or 1")


def test_an_npz_of_junk_or_with_a_huge_header_is_refused_before_reading(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"\x80\x04junk" * 10)
    message = error_at(junk, match="not a zip archive")
    assert "pickle" not in message
    huge = tmp_path / "huge.npz"
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (10**12,)})
    with zipfile.ZipFile(huge, "w") as archive:
        archive.writestr("t.npy", header.getvalue())
    error_at(huge, column="t", match="declares shape")
