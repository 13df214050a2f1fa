"""Generated walks: plan reproduction, contacts, multibody ZMP, limits, and MuJoCo playback."""

import numpy as np
import pytest

import jacomp as jc
from jacomp.sim import JointPD
from jacomp.sim.playback import play
from jacomp.trajectory.check import check_trajectory
from jacomp.trajectory.database import open_database
from jacomp.trajectory.files import Trajectory, read_trajectory, write_trajectory
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import generate_gait
from jacomp.trajectory.zmp import multibody_zmp

WALKS = {
    "biped17": GaitParameters(steps=10, length=0.06),
    "talos": GaitParameters(steps=10, length=0.1, duration=0.8, double_support=0.2, clearance=0.05),
}


@pytest.fixture(scope="module", params=sorted(WALKS))
def walk(request):
    robot = jc.load_robot(request.param)
    return robot, generate_gait(robot, WALKS[request.param])


@pytest.mark.slow
def test_walk_is_sampled_at_4ms_with_its_plan(walk):
    robot, gait = walk
    trajectory = gait.trajectory
    assert trajectory.T == pytest.approx(0.004)
    assert trajectory.joint_names == robot.joint_names
    assert gait.ik_residual < 1e-6
    assert {"plan_com_x", "plan_zmp_y", "plan_left_sole_z", "plan_support"} <= set(trajectory.plan)
    # the walk covers the planned distance: 9 advancing steps (the last one closes the feet)
    p = WALKS[robot.name]
    assert trajectory.plan["plan_com_x"][-1] - trajectory.plan["plan_com_x"][0] == pytest.approx(
        (p.steps - 1) * p.length, abs=2e-3
    )


@pytest.mark.slow
def test_walk_passes_the_check(walk):
    robot, gait = walk
    report = check_trajectory(robot, gait.trajectory)
    assert report.com_error < 1e-3 and report.sole_error < 1e-3
    assert report.slide < 1e-3 and report.penetration < 1e-6
    assert report.zmp_margin > 0.01  # the multibody ZMP stays 1 cm inside the support polygon
    assert not report.limit_violations
    assert report.passed


@pytest.mark.slow
def test_multibody_zmp_follows_the_plan(walk):
    robot, gait = walk
    trajectory = gait.trajectory
    zmp = multibody_zmp(robot, trajectory.configurations(robot), trajectory.T)
    planned = np.column_stack([trajectory.plan["plan_zmp_x"], trajectory.plan["plan_zmp_y"]])
    error = np.linalg.norm(zmp - planned, axis=1)
    assert np.median(error) < 1e-3  # the dynamics filter corrects the cart-table plan


def test_multibody_zmp_of_a_standing_robot_is_under_its_com(talos):
    q = np.tile(talos.q0, (5, 1))
    zmp = multibody_zmp(talos, q, 0.004)
    np.testing.assert_allclose(zmp, np.tile(talos.com(talos.q0)[:2], (5, 1)), atol=1e-9)


@pytest.mark.slow
def test_file_round_trip_with_limits(walk, tmp_path):
    robot, gait = walk
    for suffix in (".csv", ".npz"):
        path = write_trajectory(gait.trajectory, tmp_path / f"walk{suffix}")
        back = read_trajectory(path, robot=robot, limits="error")
        assert np.array_equal(back.q, gait.trajectory.q) and np.array_equal(back.base, gait.trajectory.base)
        assert np.array_equal(back.plan["plan_zmp_y"], gait.trajectory.plan["plan_zmp_y"])


@pytest.mark.slow
def test_playback_in_mujoco_does_not_fall(walk):
    robot, gait = walk
    result = play(robot, gait.trajectory, JointPD(robot))
    assert not result.fell
    p = WALKS[robot.name]
    travelled = result.base_final[0] - gait.trajectory.base[0, 0]
    assert travelled == pytest.approx((p.steps - 1) * p.length, abs=0.25 * (p.steps - 1) * p.length)
    assert result.base_final[2] > 0.9 * gait.trajectory.base[0, 2]
    assert result.worst_zmp_margin > -1e-9  # the measured centre of pressure never leaves the soles


@pytest.mark.slow
def test_gait_errors(scara, talos):
    with pytest.raises(jc.RobotModelError, match="not a biped"):
        generate_gait(scara, GaitParameters(steps=2))
    with pytest.raises(jc.UnreachablePlan, match=r"IK did not reach.*step length 1 m, width"):
        generate_gait(talos, GaitParameters(steps=3, length=1.0))


@pytest.mark.slow
def test_builtin_database_lists_selects_and_loads():
    robot = jc.load_robot("biped17")
    db = open_database("biped17")
    assert db.robot == "biped17"
    assert {"in-place", "forward-4cm", "turn-left"} <= set(db.names())
    assert db.select(length=0.05).name in ("forward-4cm", "forward-6cm")
    assert db.select(length=0.0).name == "in-place"
    assert db.select(turn=0.14).name == "turn-left"
    assert db.select(width=0.125, length=0.04).name == "forward-4cm-wide"
    trajectory = db.load("forward-4cm", robot)
    assert isinstance(trajectory, Trajectory) and check_trajectory(robot, trajectory).passed
    with pytest.raises(jc.GaitNotFound, match="in-place"):
        db.entry("backwards")
    with pytest.raises(jc.DatabaseFormatError, match="not a step database"):
        open_database("nowhere")


def test_playback_of_a_fixed_base_robot_reports_no_fall(scara):
    t = np.arange(50) * 0.004
    q = scara.q0 + 0.05 * np.sin(4 * t)[:, None]
    result = play(scara, Trajectory(t=t, joint_names=scara.joint_names, q=q), JointPD(scara))
    assert not result.fell and result.base_final is None and np.isnan(result.worst_zmp_margin)
    np.testing.assert_allclose(result.log.q_a[-1], q[-1], atol=0.01)


@pytest.mark.slow
def test_check_of_a_walk_without_plan_columns(walk):
    """A file from another tool: t, the base pose and the joints only."""
    robot, gait = walk
    bare = Trajectory(
        t=gait.trajectory.t,
        joint_names=gait.trajectory.joint_names,
        q=gait.trajectory.q,
        base=gait.trajectory.base,
    )
    report = check_trajectory(robot, bare)
    assert report.com_error is None and report.sole_error is None
    lines = "\n".join(report.lines())
    assert "not judged, the file has no plan_com_x/y/z columns" in lines
    assert "no planned ZMP" in lines
    assert report.passed and report.zmp_margin > 0.0  # contacts from the sole heights
    coarse = bare.resample(0.05)
    report = check_trajectory(robot, coarse)
    assert not report.zmp_reliable
    assert "too coarse to differentiate twice" in "\n".join(report.lines())


def test_database_errors_name_the_gait_or_the_folder(tmp_path):
    db = open_database("biped17")
    with pytest.raises(jc.GaitNotFound, match=r"it has: .*in-place") as info:
        db.entry("backwards")
    assert isinstance(info.value, KeyError) and info.value.name == "backwards"
    assert str(info.value).startswith("no gait 'backwards'")  # not quoted like a KeyError
    with pytest.raises(jc.InvalidParameter, match="unknown selection criteria"):
        db.select(speed=1.0)
    (tmp_path / "index.toml").write_text("robot = ")
    with pytest.raises(jc.DatabaseFormatError, match="malformed index"):
        open_database(tmp_path)
