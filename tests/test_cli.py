import csv
import re
import subprocess
import sys

import pytest

from jacomp.cli import main


@pytest.mark.slow
def test_demo_writes_a_csv_and_a_png_per_experiment(tmp_path, capsys):
    assert main(["demo", "-o", str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out
    for name in ("foot-out", "hip-shift", "hip-shift-hold-foot"):
        png, table = tmp_path / "out" / f"{name}.png", tmp_path / "out" / f"{name}.csv"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert str(table) in printed and str(png) in printed
        with table.open() as handle:
            rows = list(csv.reader(handle))
        assert rows[0][:9] == ["t", "q1", "q2", "q3", "q4", "hip_x", "hip_y", "foot_x", "foot_y"]
        assert any(column.startswith("err_") for column in rows[0][9:])
        assert len(rows) == 1 + 750  # one row per 4 ms sample over 3 s


@pytest.mark.slow
def test_scara_options_reach_the_experiment(tmp_path, capsys):
    assert main(["scara", "hip-shift", "-o", str(tmp_path), "--gamma-p", "8", "--duration", "1.5"]) == 0
    with (tmp_path / "hip-shift.csv").open() as handle:
        assert sum(1 for _ in handle) == 1 + 375


@pytest.mark.parametrize(
    "args, message",
    [
        (["scara", "foot-out", "--k", "-1"], "argument --k: -1 is outside its valid range [0, 1e+06]"),
        (["scara", "foot-out", "--T", "0"], "argument --T: 0 is outside its valid range (0, 1]"),
        (["scara", "foot-out", "--gamma-p", "0"], "argument --gamma-p: 0 is outside its valid range (0,"),
        (["scara", "foot-out", "--kd", "-5"], "argument --kd: -5 is outside its valid range (0,"),
    ],
)
def test_bad_input_is_a_one_line_error(tmp_path, capsys, args, message):
    assert main([*args, "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.slow
def test_console_script_exit_code_without_traceback(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "jacomp", "scara", "foot-out", "--k", "-1", "-o", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2
    assert run.stderr.startswith("jacomp: error:") and "Traceback" not in run.stderr


def test_robots_lists_the_builtins(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    assert "scara4" in out and "talos" in out and "left_sole_link" in out
    lines = [line for line in out.splitlines() if "walking: " in line]
    walking = {line.split()[0]: line.split("walking: ")[-1] for line in lines}
    assert walking == {
        "biped17": "com law, step adjustment (gain = 0.7, catch_up = 2)",
        "talos": "zmp law, body attitude K_A 1 1/s, landing attitude K_L 5 1/s, "
        "step adjustment (gain = 0.5, backward_gain = 1, final_gain = 1, catch_up = 2)",
        "g1": "com law, body attitude K_A 1 1/s, landing attitude K_L 5 1/s, foot damping D 300 N m s/rad, "
        "step adjustment (gain = 0.5)",
    }


@pytest.mark.slow
def test_gait_check_and_play_commands(tmp_path, capsys):
    walk = tmp_path / "walk.csv"
    assert main(["gait", "biped17", "--steps", "4", "--length", "0.05", "-o", str(walk)]) == 0
    out = capsys.readouterr()
    assert (
        walk.is_file()
        and (tmp_path / "walk_footprints.png").is_file()
        and (tmp_path / "walk_joints.png").is_file()
    )
    assert "100%" in out.err  # the progress (one line per quarter when not a terminal)
    header = walk.read_text().splitlines()
    assert header[0] == "# jacomp trajectory v1"
    columns = next(line for line in header if line.startswith("t,")).split(",")
    assert columns[1:4] == ["left_hip_yaw", "left_hip_roll", "left_hip_pitch"] and "base_qw" in columns
    assert main(["check", "biped17", str(walk)]) == 0
    assert "passed" in capsys.readouterr().out
    log = tmp_path / "play.csv"
    assert main(["play", "biped17", str(walk), "--log", str(log)]) == 0
    out = capsys.readouterr().out
    assert "stayed up" in out and "worst margin" in out and "final base" in out
    assert log.read_text().splitlines()[0].startswith("t,left_hip_yaw")


@pytest.mark.slow
def test_play_renders_an_animation(tmp_path, capsys):
    walk = tmp_path / "walk.npz"
    assert main(["gait", "biped17", "--steps", "2", "--no-plots", "-o", str(walk)]) == 0
    gif = tmp_path / "walk.gif"
    assert main(["play", "biped17", str(walk), "--gif", str(gif)]) == 0
    err = capsys.readouterr().err
    if "no animation" in err:  # a machine without OpenGL degrades with a clear message
        assert "libosmesa6" in err
        pytest.skip("offscreen rendering unavailable here")
    assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")


def test_db_commands(tmp_path, capsys):
    assert main(["db", "list"]) == 0
    out = capsys.readouterr().out
    assert "forward-4cm" in out and "turn-left" in out
    target = tmp_path / "chosen.csv"
    assert main(["db", "select", "--length", "0.06", "-o", str(target)]) == 0
    assert "forward-6cm" in capsys.readouterr().out and target.is_file()


def test_check_reports_a_bad_file_with_its_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,left_hip_yaw\n0.0,0.0\n0.004,nan\n")
    assert main(["check", "biped17", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("jacomp: error:") and "bad.csv" in err


@pytest.mark.slow
def test_analyze_writes_the_report(tmp_path, capsys):
    from jacomp.trajectory.database import open_database

    walk = open_database("biped17").root / "forward-4cm.npz"
    out = tmp_path / "report"
    assert main(["analyze", "biped17", str(walk), "--k", "0,1e-5,1e-4", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "recommended k =" in printed and "report.html" in printed
    assert (out / "report.html").stat().st_size > 10_000
    assert {p.name for p in out.glob("fig*.png")} >= {
        "fig6_singular_values.png",
        "fig10_gamma.png",
        "fig11_damping.png",
    }


@pytest.mark.slow
def test_analyze_a_fixed_base_robot_needs_tasks(tmp_path, capsys):
    import numpy as np

    from jacomp.models import load_robot
    from jacomp.trajectory.files import Trajectory, write_trajectory

    scara = load_robot("scara4")
    t = np.arange(100) * 0.004
    q = scara.q0 + 0.3 * np.sin(2 * t)[:, None] * np.array([1.0, -1.0, 0.5, 0.2])
    path = write_trajectory(Trajectory(t=t, joint_names=scara.joint_names, q=q), tmp_path / "swing.csv")
    assert main(["analyze", "scara4", str(path), "-o", str(tmp_path / "r")]) == 2
    assert "--tasks" in capsys.readouterr().err
    assert main(["analyze", "scara4", str(path), "--tasks", "hip:xy,foot:xy", "-o", str(tmp_path / "r")]) == 0


def test_stability_command(capsys):
    assert main(["stability", "--gamma-p", "5"]) == 0
    out = capsys.readouterr().out
    assert "STABLE" in out and "largest stable Γ_P" in out
    assert main(["stability", "--gamma-p", "40"]) == 1
    assert "UNSTABLE" in capsys.readouterr().out


@pytest.mark.slow
def test_scara_limiter_and_lyapunov_columns(tmp_path, capsys):
    assert (
        main(["scara", "foot-out", "--gamma-p", "20", "--limiter", "--duration", "4", "-o", str(tmp_path)])
        == 0
    )
    header = (tmp_path / "foot-out.csv").read_text().splitlines()[0].split(",")
    assert header[-4:] == ["V", "V_dot", "V_dot_measured", "bound_violations"]
    assert "settled to 1 mm at 2." in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        ["scara", "foot-out", "--gamma-p", "1e300"],
        ["scara", "foot-out", "--gamma-p", "nan"],
        ["scara", "foot-out", "--duration", "1e9"],
        ["check", "biped17", "walk.csv", "--tolerance", "-1"],
        ["db", "select", "--length", "nan"],
        ["gait", "biped17", "--steps", "0"],
        ["gait", "biped17", "--turn", "90"],
        ["play", "biped17", "walk.csv", "--learning-rate", "1.5"],
        ["play", "biped17", "walk.csv", "--slope", "inf"],
        ["trials", "x.toml", "-o", "out", "--workers", "0"],
    ],
)
def test_out_of_range_options_are_refused_with_their_range(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("jacomp: error: jacomp ") and err.count("\n") == 1
    assert "valid range" in err or "finite" in err


def test_gait_feet_that_would_overlap_are_refused(tmp_path, capsys):
    assert main(["gait", "biped17", "--width", "0.05", "-o", str(tmp_path / "w.csv")]) == 2
    assert "feet would overlap" in capsys.readouterr().err
    assert not (tmp_path / "w.csv").exists()


def test_gain_options_have_the_tasks_names_and_keep_the_former_ones():
    from jacomp.cli import build_parser

    parser = build_parser()
    for command in (["scara", "foot-out"], ["stability"]):
        new = parser.parse_args([*command, "--gain-p", "7", "--gain-d", "0.2"])
        old = parser.parse_args([*command, "--gamma-p", "7", "--gamma-d", "0.2"])
        assert (new.gain_p, new.gain_d) == (old.gain_p, old.gain_d) == (7.0, 0.2)
    assert "--gamma-p" not in parser._subparsers._group_actions[0].choices["stability"].format_help()


def test_the_sample_period_option_is_T_and_keeps_its_former_name():
    from jacomp.cli import build_parser

    parser = build_parser()
    analyze = ["analyze", "biped17", "w.csv"]
    new, old = (parser.parse_args([*analyze, option, "0.004"]) for option in ("--T", "--period"))
    assert new.T == old.T == 0.004
    assert parser.parse_args(["stability", "--T", "0.002"]).T == 0.002
    assert "--period" not in parser._subparsers._group_actions[0].choices["analyze"].format_help()


@pytest.mark.parametrize(
    "args",
    [
        ["scara", "foot-out", "--kp", "-inf"],
        ["scara", "foot-out", "--kd", "-5e-2"],
        ["stability", "--kp", "-inf"],
        ["db", "select", "--width", "-inf"],
    ],
)
def test_a_negative_number_reaches_the_options_validator(tmp_path, capsys, args):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "expected one argument" not in err
    assert f"argument {args[-2]}" in err and ("finite" in err or "outside its valid range" in err)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["stability", "--kp", "1e7"], r"unstable already at Γ_P = 0\.1 1/s with K_P = 1e\+07"),
        (["stability", "--gamma-d", "1000"], "Γ_D = 1000"),
        (["stability", "--q", "10,10,10,10"], "--q: stance_ankle = 10 rad is beyond its limit"),
        (["stability", "--q", "1e300,0,0,0"], "beyond its limit"),
        (["db", "select", "--length", "1"], "no gait of .* near length = 1"),
        (["gait", "biped17", "--steps", "1", "--length", "1"], "a walk of one step has no step length"),
        (["scara", "foot-out", "--duration", "0.001"], "duration 0.001 s is shorter than two samples"),
    ],
)
def test_values_in_an_options_range_that_make_no_sense_are_refused_in_its_words(capsys, args, message):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert re.search(message, err), err
    assert "`low`" not in err and "`high`" not in err


def test_analyze_k_values_and_resampling_are_bounded(tmp_path, capsys):
    trajectory = tmp_path / "w.csv"
    assert main(["db", "select", "--length", "0.04", "-o", str(trajectory)]) == 0
    assert main(["analyze", "biped17", str(trajectory), "--k", "0,1e300", "-o", str(tmp_path / "r")]) == 2
    assert "--k: 1e+300 is outside its valid range" in capsys.readouterr().err
    assert main(["analyze", "biped17", str(trajectory), "--T", "1e-6", "-o", str(tmp_path / "r")]) == 2
    assert "--T 1e-06" in capsys.readouterr().err


def test_play_refuses_gains_the_loops_cannot_integrate(tmp_path, capsys):
    walk = tmp_path / "w.csv"
    assert main(["db", "select", "--length", "0.04", "-o", str(walk)]) == 0
    assert main(["play", "biped17", str(walk), "--kp", "1e7"]) == 2
    assert "unstable at the simulation's timestep 1 ms" in capsys.readouterr().err
    assert main(["play", "biped17", str(walk), "--compensate", "com", "--gain-p", "1000"]) == 2
    assert "Γ_P T = 4 >= 2" in capsys.readouterr().err


def test_a_diverging_simulation_is_named_with_the_mass_scale(tmp_path, capsys):
    assert main(["scara", "foot-out", "--duration", "0.3", "--mass-scale", "0.001", "-o", str(tmp_path)]) == 2
    assert "the simulation diverged" in (err := capsys.readouterr().err) and "mass scale 0.001" in err
    assert not list(tmp_path.iterdir())
