"""The Sec. III experiments against the issue's tolerances, and the Γ_P oscillation onset."""

from dataclasses import replace

import numpy as np
import pytest

from jacomp.experiments.scara import (
    EXPERIMENTS,
    ScaraSettings,
    oscillation_growth,
    oscillation_onset,
    plot_posture,
    run_experiment,
)
from jacomp.tasks import DEFAULT_GAIN_P


@pytest.fixture(scope="module")
def results():
    return {name: run_experiment(name) for name in EXPERIMENTS}


@pytest.mark.slow
@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_settles_within_1mm_in_2s(results, name):
    result = results[name]
    assert result.settling_time <= 2.0
    assert result.task_error[-1] < 1e-3
    moved = "foot" if name == "foot-out" else "hip"
    final = getattr(result.log, moved)[-1]
    np.testing.assert_allclose(final, result.target, atol=1e-3)


@pytest.mark.slow
def test_targets_are_the_papers(results):
    np.testing.assert_allclose(results["foot-out"].target, [2.2, 0.0])
    np.testing.assert_allclose(results["hip-shift"].target, [0.3, 1.0])
    np.testing.assert_allclose(results["hip-shift-hold-foot"].target, [0.4, 1.0])


@pytest.mark.slow
def test_hip_shift_moves_the_foot_unintentionally(results):
    assert results["hip-shift"].foot_drift[-1] > 0.05


@pytest.mark.slow
def test_hold_foot_keeps_the_foot(results):
    drift = results["hip-shift-hold-foot"].foot_drift
    assert drift[-1] < 1e-3
    assert drift.max() < 0.02


@pytest.mark.slow
def test_log_columns_and_rows(results):
    log = results["foot-out"].log
    names = list(log.columns())
    assert names[:9] == ["t", "q1", "q2", "q3", "q4", "hip_x", "hip_y", "foot_x", "foot_y"]
    assert names[9:11] == ["err_foot_x", "err_foot_y"]
    assert len(log) == round(ScaraSettings().duration / ScaraSettings().T)
    np.testing.assert_allclose(np.diff(log.t), ScaraSettings().T, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("name", EXPERIMENTS)
def test_vertical_plane_with_gravity(name):
    result = run_experiment(name, ScaraSettings(plane="vertical"))
    assert result.settling_time <= 2.0
    if name == "hip-shift-hold-foot":
        assert result.foot_drift[-1] < 1e-3 and result.foot_drift.max() < 0.02


@pytest.mark.slow
def test_compensation_absorbs_a_plant_mass_error():
    result = run_experiment("hip-shift-hold-foot", ScaraSettings(mass_scale=1.5))
    assert result.settling_time <= 2.0 and result.foot_drift[-1] < 1e-3


@pytest.mark.slow
def test_too_high_gamma_p_oscillates_where_the_onset_says():
    """Sec. IV: the outer loop must stay below the PD bandwidth. Onset for the default gains."""
    settings = ScaraSettings(duration=8.0)
    onset = oscillation_onset("foot-out", settings, tolerance=0.25)
    assert 15.0 < onset < 22.0  # measured 18.7 1/s with K_P = 2000, K_D = 90, Γ_D = 0.1
    assert onset > 3 * DEFAULT_GAIN_P  # the default keeps a margin
    assert oscillation_growth("foot-out", replace(settings, gain_p=0.85 * onset)) < 1.0
    assert oscillation_growth("foot-out", replace(settings, gain_p=1.15 * onset)) > 1.0
    # a softer PD loop (lower bandwidth) lowers the onset
    soft = oscillation_onset("foot-out", replace(settings, K_P=400.0, K_D=40.0), tolerance=0.25)
    assert soft < 0.6 * onset


@pytest.mark.parametrize("plane", ["horizontal", "vertical"])
def test_plot_posture_writes_the_readme_picture(tmp_path, plane):
    path = plot_posture(tmp_path / "q0.png", plane=plane)
    assert path == tmp_path / "q0.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
