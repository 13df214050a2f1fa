"""The trajectory analysis of Sec. IV–V on real walks: pipeline values, support choice, report."""

import json

import numpy as np
import pytest

import jacomp as jc
from jacomp.analysis.jacobians import jacobians_along, parse_task_set, support_sequence
from jacomp.analysis.report import write_report
from jacomp.analysis.trajectory_analysis import analyze_trajectory
from jacomp.trajectory.database import open_database
from jacomp.trajectory.files import Trajectory


@pytest.fixture(scope="module")
def biped():
    return jc.load_robot("biped17")


@pytest.fixture(scope="module")
def walk(biped):
    return open_database("biped17").load("forward-4cm", biped)


def test_jacobians_along_match_the_stack_at_samples(biped, walk):
    J = jacobians_along(biped, walk, "com:xy,swing_sole:xyz")
    assert J.shape == (len(walk), 5, 17)
    support = support_sequence(biped, walk)
    q = walk.configurations(biped)
    for index in (0, len(walk) // 3, len(walk) // 2):
        stance = ("left", "right")[support[index]]
        swing = ("right", "left")[support[index]]
        tasks = [jc.ComTask(biped, axes="xy"), jc.FrameTask(biped, f"{swing}_sole", axes="xyz")]
        stack = jc.TaskStack(biped, tasks, support=f"{stance}_sole")
        np.testing.assert_allclose(J[index], stack.jacobian(q[index]), atol=1e-12)


@pytest.mark.slow
def test_analysis_series_against_numpy(biped, walk):
    analysis = analyze_trajectory(biped, walk, task_sets=["com:xy,swing_sole:xyz", "com:xy"])
    J = jacobians_along(biped, walk, "com:xy,swing_sole:xyz")
    for index in (10, len(walk) // 2, len(walk) - 5):
        pinv = np.linalg.pinv(J[index])
        sigma = np.linalg.svd(pinv, compute_uv=False)
        assert analysis.series["sigma_1"][index] == pytest.approx(sigma[0], rel=1e-9)
        assert analysis.series["sigma_m"][index] == pytest.approx(sigma[-1], rel=1e-9)
        assert analysis.series["kappa"][index] == pytest.approx(np.linalg.cond(J[index]), rel=1e-9)
        previous = np.linalg.pinv(J[index - 1])
        assert analysis.series["delta"][index] == pytest.approx(np.abs(pinv - previous).sum(), rel=1e-8)
        k = 1e-4
        sr = J[index].T @ np.linalg.inv(J[index] @ J[index].T + k * np.eye(5))
        assert analysis.series["kappa_sr[0.0001]"][index] == pytest.approx(np.linalg.cond(sr), rel=1e-8)
        gamma = np.abs(J[index] @ sr - np.eye(5)).sum()
        assert analysis.series["gamma[0.0001]"][index] == pytest.approx(gamma, rel=1e-8)
    # adding the swing sole to the CoM worsens the conditioning (Fig. 7)
    assert np.median(analysis.series["kappa[com:xy,swing_sole:xyz]"]) > np.median(
        analysis.series["kappa[com:xy]"]
    )
    assert analysis.recommendation.k in analysis.k_values
    assert len(analysis.worst) == 3 and all(len(w.joints) == 3 for w in analysis.worst)


def test_support_without_a_plan_follows_the_lower_sole(biped, walk):
    planned = support_sequence(biped, walk)
    bare = Trajectory(t=walk.t, joint_names=walk.joint_names, q=walk.q, base=walk.base)
    found = support_sequence(biped, bare)
    lifted = np.abs(walk.plan["plan_left_sole_z"] - walk.plan["plan_right_sole_z"]) > 1e-3  # hysteresis
    assert lifted.sum() > len(walk) / 3
    np.testing.assert_array_equal(found[lifted], planned[lifted])


def test_a_constant_trajectory_has_no_difference(biped):
    q = np.tile(biped.joints(biped.q0), (50, 1))
    base = np.tile(biped.q0[:7], (50, 1))
    still = Trajectory(t=np.arange(50) * 0.004, joint_names=biped.joint_names, q=q, base=base)
    analysis = analyze_trajectory(biped, still, task_sets=["com:xy"])
    np.testing.assert_array_equal(analysis.series["delta"], 0.0)


@pytest.mark.slow
def test_report_is_self_contained_with_every_series(biped, walk, tmp_path):
    analysis = analyze_trajectory(biped, walk, task_sets=["com:xy,swing_sole:xyz", "com:xy"])
    report = write_report(analysis, tmp_path / "report")
    text = report.read_text()
    assert text.count("data:image/png;base64,") == 6 and "<img" in text and 'src="fig' not in text
    assert "Recommended SR weighting" in text and "dominant joints" in text
    for name in (
        "fig6_singular_values",
        "fig7_task_sets",
        "fig8_difference",
        "fig9_sr_condition",
        "fig10_gamma",
    ):
        assert (tmp_path / "report" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    header = (tmp_path / "report" / "series.csv").read_text().splitlines()[0].split(",")
    assert header[:1] == ["t"] and "delta" in header and "gamma[0.0001]" in header and header[-1] == "support"
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert summary["recommended_k"] == analysis.recommendation.k
    assert set(summary["series"]["kappa"]) == {"min", "median", "max", "argmax"}


def test_task_set_syntax():
    assert parse_task_set("com:xy, left_sole:xyz/z") == (("com", "xy", ""), ("left_sole", "xyz", "z"))
    with pytest.raises(jc.InvalidTaskSet, match="NAME:AXES"):
        parse_task_set("com")
    with pytest.raises(jc.InvalidAxes):
        parse_task_set("com:xw")
