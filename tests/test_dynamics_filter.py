"""Kajita's dynamics filter: the multibody ZMP of generated gaits follows the planned ZMP."""

import numpy as np
import pytest

import jacomp as jc
from jacomp.trajectory.check import check_trajectory
from jacomp.trajectory.dynamics_filter import DEFAULT_ITERATIONS, filter_com
from jacomp.trajectory.files import Trajectory, read_trajectory, write_trajectory
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import generate_gait
from jacomp.trajectory.preview import PreviewController
from jacomp.trajectory.zmp import ZmpResidual, multibody_zmp, zmp_residual

WALKS = {
    "biped17": GaitParameters(steps=3, length=0.06),
    "talos": GaitParameters(steps=3, length=0.1),
    "g1": GaitParameters(steps=3, length=0.06),
}
MEDIAN_FACTOR = 5.0
"""The filter divides the median residual at least by this (measured on these walks: 11-68)."""
WORST_FACTOR = 2.0
"""... and the worst by this (measured: 2.7-5.5). What is left of the worst are single samples
at lift-off and touch-down, where the swing sole's acceleration jumps."""


@pytest.fixture(scope="module", params=sorted(WALKS))
def gaits(request):
    robot = jc.load_robot(request.param)
    parameters = WALKS[request.param]
    return robot, generate_gait(robot, parameters, dynamics_filter=0), generate_gait(robot, parameters)


@pytest.mark.slow
def test_filter_reduces_the_multibody_zmp_residual(gaits):
    robot, plain, filtered = gaits
    before, after = plain.zmp_residual, filtered.zmp_residual
    assert filtered.filter_residuals[0] == before and filtered.filter_residuals[-1] == after
    assert len(filtered.filter_residuals) == 1 + DEFAULT_ITERATIONS
    assert after.median < before.median / MEDIAN_FACTOR
    assert after.worst < before.worst / WORST_FACTOR
    # the recorded residual is that of the trajectory itself, against the planner's ZMP
    trajectory = filtered.trajectory
    zmp = multibody_zmp(robot, trajectory.configurations(robot), trajectory.T)
    planned = np.column_stack([trajectory.plan["plan_zmp_x"], trajectory.plan["plan_zmp_y"]])
    assert zmp_residual(zmp, planned) == pytest.approx(after)
    np.testing.assert_array_equal(planned, plain.samples.zmp)  # the ZMP plan is not changed


@pytest.mark.slow
def test_filtered_gaits_pass_the_check(gaits):
    robot, plain, filtered = gaits
    report = check_trajectory(robot, filtered.trajectory)
    assert report.passed, report.lines()
    assert report.com_error < 1e-6  # the IK was redone on the corrected CoM, the plan columns hold it
    assert report.zmp_residual == pytest.approx(filtered.zmp_residual)
    line = next(line for line in report.lines() if "follows the plan" in line)
    assert line.startswith("info ") and f"worst {filtered.zmp_residual.worst * 1e3:.1f} mm" in line
    # the correction is small: a few mm on the CoM
    com_shift = np.hypot(
        filtered.trajectory.plan["plan_com_x"] - plain.trajectory.plan["plan_com_x"],
        filtered.trajectory.plan["plan_com_y"] - plain.trajectory.plan["plan_com_y"],
    )
    assert 1e-4 < com_shift.max() < 0.01


@pytest.mark.slow
def test_residual_metadata_round_trips(gaits, tmp_path):
    _, plain, filtered = gaits
    for gait in (plain, filtered):
        value = gait.trajectory.metadata["zmp_residual"]
        median, worst = (float(item.split("=")[1]) for item in value.split())
        assert (median, worst) == pytest.approx(gait.zmp_residual, rel=1e-5)
        for suffix in (".csv", ".npz"):
            back = read_trajectory(write_trajectory(gait.trajectory, tmp_path / f"walk{suffix}"))
            assert back.metadata["zmp_residual"] == value
    assert "dynamics_filter=0" in plain.trajectory.metadata["generator"]
    assert f"dynamics_filter={DEFAULT_ITERATIONS}" in filtered.trajectory.metadata["generator"]


def test_filter_keeps_only_improving_passes(talos):
    T = 0.004
    q = np.tile(talos.q0, (300, 1))
    com = np.tile(talos.com(talos.q0)[:2], (300, 1))
    zmp_ref = com + np.array([0.01, 0.0])  # a reference a standing robot misses by 1 cm
    preview = PreviewController(com_height=talos.com(talos.q0)[2], T=T)
    result = filter_com(talos, preview, zmp_ref, com, q, realise=lambda c: q, iterations=3)
    assert result.iterations == 0
    np.testing.assert_array_equal(result.com, com)
    np.testing.assert_array_equal(result.q, q)
    assert result.residual == ZmpResidual(pytest.approx(0.01), pytest.approx(0.01))


@pytest.mark.slow
def test_check_without_a_zmp_plan_reports_none(gaits):
    robot, plain, _ = gaits
    trajectory = plain.trajectory
    plan = {k: v for k, v in trajectory.plan.items() if not k.startswith("plan_zmp")}
    stripped = Trajectory(
        t=trajectory.t, joint_names=trajectory.joint_names, q=trajectory.q, base=trajectory.base, plan=plan
    )
    report = check_trajectory(robot, stripped)
    assert report.zmp_residual is None
    assert any("no planned ZMP" in line for line in report.lines())


def test_filter_errors(talos):
    preview = PreviewController(com_height=0.9)
    q = np.tile(talos.q0, (10, 1))
    com = np.zeros((10, 2))
    for bad in (-1, 1.5, True):
        with pytest.raises(jc.InvalidParameter, match="iterations"):
            filter_com(talos, preview, com, com, q, realise=lambda c: q, iterations=bad)
        with pytest.raises(jc.InvalidParameter, match="dynamics_filter"):
            generate_gait(talos, GaitParameters(steps=1), dynamics_filter=bad)
    with pytest.raises(jc.ShapeMismatch, match="zmp_ref"):
        filter_com(talos, preview, com[:5], com, q, realise=lambda c: q)
    with pytest.raises(jc.ShapeMismatch, match="zmp_plan"):
        zmp_residual(np.zeros((3, 2)), np.zeros((4, 2)))
