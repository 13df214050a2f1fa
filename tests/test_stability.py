"""The linear stability certificate against MuJoCo, its limits, structure and input checks."""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc
from jacomp.analysis.stability import (
    DEFAULT_PLANT_MODEL,
    StabilityCertificate,
    certificate,
    largest_stable_gain,
)
from jacomp.experiments.scara import ScaraSettings, oscillation_onset, run_experiment
from jacomp.sim import JointPD, MujocoPlant

DEFAULTS = ScaraSettings()


def scara_gains(settings: ScaraSettings = DEFAULTS) -> dict:
    return {"K_P": settings.K_P, "K_D": settings.K_D, "T": settings.T, "k": settings.k}


@pytest.fixture(scope="module")
def q_final(scara) -> np.ndarray:
    """Where foot-out settles: the equilibrium whose oscillation the simulation measures."""
    return run_experiment("foot-out").q_final


@pytest.fixture
def foot(scara) -> jc.FrameTask:
    return jc.FrameTask(scara, "foot", axes="xy")


@pytest.mark.slow
@pytest.mark.parametrize(
    "change",
    [{}, {"gain_d": 0.0}, {"K_P": 400.0, "K_D": 40.0}],
    ids=["defaults", "no-gamma-d", "soft-pd"],
)
def test_largest_stable_gain_predicts_the_simulated_onset(scara, foot, q_final, change):
    settings = replace(ScaraSettings(duration=8.0), **change)
    simulated = oscillation_onset("foot-out", settings, tolerance=0.25)
    predict = lambda q: largest_stable_gain(  # noqa: E731
        scara, [foot], q=q, gain_d=settings.gain_d, **scara_gains(settings)
    )
    at_final, at_start = predict(q_final), predict(scara.q0)
    print(f"{change}: predicted {at_final:.2f} (at q0 {at_start:.2f}), simulated {simulated:.2f} 1/s")
    assert at_final == pytest.approx(simulated, rel=0.2)
    assert abs(at_final - simulated) < abs(at_start - simulated)  # linearise where it settles


@pytest.mark.slow
def test_spectral_radius_below_one_at_defaults_and_above_at_twice_the_limit(scara, foot, q_final):
    gains = scara_gains()
    limit = largest_stable_gain(scara, [foot], q=q_final, gain_d=DEFAULTS.gain_d, **gains)
    at = lambda gain_p: certificate(  # noqa: E731
        scara, [foot], q=q_final, gain_p=gain_p, gain_d=DEFAULTS.gain_d, **gains
    )
    assert at(DEFAULTS.gain_p).stable and at(DEFAULTS.gain_p).spectral_radius < 1.0
    assert not at(2 * limit).stable and at(2 * limit).spectral_radius > 1.0
    assert at(limit - 0.01).spectral_radius < 1.0 < at(limit + 0.01).spectral_radius


@pytest.mark.parametrize("gain_d", [0.0, 0.1, 0.5])
def test_small_T_and_a_perfect_pd_give_the_ideal_task_dynamics(scara, foot, gain_d):
    # λ = Γ_P / (1 + Γ_D) << K_P / K_D (PD lag) << 1 / T << K_D / M: q̇ follows q̇_d.
    gain_p, T = 5.0, 1e-4
    cert = certificate(
        scara, [foot], q=scara.q0, K_P=1e6, K_D=1e4, gain_p=gain_p, gain_d=gain_d,
        T=T, k=1e-4, plant_model="continuous",
    )  # fmt: skip
    rates = np.sort(-np.log(np.abs(cert.eigenvalues)) / T)
    ideal = gain_p / (1.0 + gain_d)
    np.testing.assert_allclose(rates[:2], ideal, rtol=1e-2)  # one mode per task row
    assert rates[2] > 10 * ideal  # the rest is the PD, much faster
    # The slow modes lie within 5e-4 of 1: a threshold on |λ - 1| could not tell them apart.
    assert abs(cert.eigenvalues[0] - np.exp(-ideal * T)) < 1e-2 * ideal * T


@pytest.mark.parametrize(
    ("tasks", "constraints", "structural"),
    [
        ([("foot", "xy")], [], 2),
        ([("foot", "x")], [], 3),
        ([("hip", "xy"), ("foot", "xy")], [], 0),
        # The held foot is a velocity constraint: its position drift is neutral too, n - m_t.
        ([("hip", "xy")], [("foot", "xy")], 2),
    ],
)
def test_structural_eigenvalues_are_the_equilibria(scara, tasks, constraints, structural):
    make = lambda rows: [jc.FrameTask(scara, frame, axes=axes) for frame, axes in rows]  # noqa: E731
    cert = certificate(
        scara, make(tasks), [jc.Constraint(t) for t in make(constraints)], q=scara.q0,
        gain_p=5.0, gain_d=0.1, **scara_gains(),
    )  # fmt: skip
    n = scara.n_joints
    assert cert.structural_count == structural == cert.structural_basis.shape[1]
    assert cert.eigenvalues.shape == (3 * n - structural,)
    full = np.linalg.eigvals(cert.matrix)
    assert np.count_nonzero(np.abs(full - 1.0) < 1e-9) == structural
    assert np.abs(cert.eigenvalues - 1.0).min() > 1e-3
    basis = cert.structural_basis
    np.testing.assert_allclose(cert.matrix @ basis, basis, atol=1e-12)
    np.testing.assert_allclose(basis.T @ basis, np.eye(structural), atol=1e-12)


def test_stretched_out_singular_and_beyond_the_integrator(scara, foot):
    # Stretched out, the foot Jacobian has rank 1 (the SR-inverse keeps the loop defined): one
    # more equilibrium direction. There λ_min(M) = 0.03 kg m², so K_D dt / λ_min(M) = 3 > 2 and
    # the explicit PD at 1 kHz diverges by itself, which only the "euler" model sees.
    stretched = np.zeros(4)
    args = {"q": stretched, "gain_d": 0.1, **scara_gains()}
    euler = certificate(scara, [foot], gain_p=1.0, plant_model="euler", **args)
    analogue = certificate(scara, [foot], gain_p=1.0, plant_model="continuous", **args)
    assert euler.structural_count == analogue.structural_count == 3
    assert analogue.stable and euler.spectral_radius > 2.0
    pd, plant = JointPD(scara, K_P=DEFAULTS.K_P, K_D=DEFAULTS.K_D), MujocoPlant(scara)
    plant.set_state(stretched + 1e-6, np.zeros(4))
    for _ in range(200):  # 0.2 s of the PD alone, holding q_d = stretched
        plant.step(pd.torque(stretched, np.zeros(4), *plant.joint_state()))
    assert np.abs(plant.joint_state()[0]).max() > 1e-2  # grew 10^4-fold: MuJoCo diverges too


@pytest.mark.parametrize(
    ("mount", "compensated"), [("horizontal", False), ("vertical", False), ("vertical", True)]
)
def test_one_sample_map_matches_mujoco(mount, compensated):
    """A z against one compensator sample and four physics steps of the real loop, |z| = 1e-6."""
    robot = jc.load_robot("scara4", mount=mount)
    axes, idx = ("xy", [0, 1]) if mount == "horizontal" else ("xz", [0, 2])
    q_star = robot.q0 + np.array([-0.1, 0.08, 0.12, -0.05])
    K_P, K_D, T = 2000.0, 90.0, 0.004
    # Without compensation the PD holds gravity with an offset: q_d = q* + g(q*) / K_P.
    gravity = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q_star)
    dq_star = q_star - robot.q0 + (0.0 if compensated else gravity / K_P)
    task = jc.FrameTask(robot, "foot", axes=axes, gain_p=5.0, gain_d=0.1)
    task.set_target(robot.frame_placement(q_star, "foot").translation[idx])
    z = 1e-6 * np.random.default_rng(7).standard_normal(12)
    compensator = jc.Compensator(robot, [task], T=T, inverse=jc.SRInverse(1e-4))
    compensator.reset(dq_star + z[8:])
    pd = JointPD(robot, K_P=K_P, K_D=K_D, compensation="gravity" if compensated else "none")
    plant = MujocoPlant(robot, timestep=0.001)
    plant.set_state(q_star + z[:4], z[4:8])
    q_a, v_a = plant.state()
    correction = compensator.step(q_t=robot.q0, v_t=np.zeros(4), q_a=q_a, v_a=v_a)
    for _ in range(4):
        plant.step(pd.torque(correction.q_d, correction.v_d, *plant.joint_state()))
    q_next, v_next = plant.state()
    z_next = np.concatenate([q_next - q_star, v_next, compensator.dq - dq_star])

    def mismatch(plant_model: str, gravity_compensation: bool = compensated) -> float:
        cert = certificate(
            robot, [jc.FrameTask(robot, "foot", axes=axes)], q=q_star, K_P=K_P, K_D=K_D,
            gain_p=5.0, gain_d=0.1, T=T, k=1e-4, plant_model=plant_model,
            gravity_compensation=gravity_compensation,
        )  # fmt: skip
        return np.linalg.norm(cert.matrix @ z - z_next) / np.linalg.norm(z_next)

    assert DEFAULT_PLANT_MODEL == "euler"
    assert mismatch("euler") < 1e-5  # the simulation's own discretisation, up to O(|z|)
    assert mismatch("continuous") > 1e-2  # an analogue PD is a different loop at 1 kHz
    if mount == "vertical" and not compensated:  # ∂g/∂q matters
        assert mismatch("euler", gravity_compensation=True) > 100 * mismatch("euler")


def test_gains_per_joint_and_per_row_equal_scalars(scara, foot):
    common = {"q": scara.q0, "T": 0.004, "k": 1e-4}
    scalar = certificate(scara, [foot], K_P=2000.0, K_D=90.0, gain_p=5.0, gain_d=0.1, **common)
    vector = certificate(
        scara, [foot], K_P=[2000.0] * 4, K_D=[90.0] * 4, gain_p=[5.0, 5.0], gain_d=[0.1, 0.1], **common
    )
    np.testing.assert_allclose(vector.eigenvalues, scalar.eigenvalues)
    assert isinstance(scalar, StabilityCertificate)
    anisotropic = certificate(scara, [foot], K_P=2000.0, K_D=90.0, gain_p=[5.0, 50.0], gain_d=0.1, **common)
    assert anisotropic.spectral_radius != pytest.approx(scalar.spectral_radius)


def test_continuous_model_ignores_the_timestep(scara, foot):
    args = {"q": scara.q0, "gain_p": 5.0, "gain_d": 0.1, "plant_model": "continuous", **scara_gains()}
    a = certificate(scara, [foot], timestep=0.001, **args)
    b = certificate(scara, [foot], timestep=0.0003, **args)  # not a divisor of T: unused here
    np.testing.assert_allclose(a.eigenvalues, b.eigenvalues)


GOOD = {"K_P": 2000.0, "K_D": 90.0, "gain_p": 5.0, "gain_d": 0.1, "T": 0.004, "k": 1e-4}


@pytest.mark.parametrize(
    ("change", "error"),
    [
        ({"K_P": 0.0}, jc.InvalidGain),
        ({"K_D": -1.0}, jc.InvalidGain),
        ({"K_P": [2000.0, 2000.0, 0.0, 2000.0]}, jc.InvalidGain),
        ({"gain_p": 0.0}, jc.InvalidGain),
        ({"gain_p": [5.0, -5.0]}, jc.InvalidGain),
        ({"gain_d": -0.1}, jc.InvalidGain),
        ({"T": 0.0}, jc.InvalidParameter),
        ({"T": -0.004}, jc.InvalidParameter),
        ({"T": 0.0045}, jc.InvalidParameter),  # not a multiple of the 1 ms physics step
        ({"timestep": 0.0}, jc.InvalidParameter),
        ({"k": -1e-4}, jc.InvalidParameter),
        ({"plant_model": "rk4"}, jc.InvalidParameter),
        ({"q": np.zeros(3)}, jc.ShapeMismatch),
        ({"q": np.full(4, np.nan)}, jc.NonFiniteValue),
        ({"K_P": [2000.0] * 3}, jc.ShapeMismatch),
        ({"gain_p": [5.0] * 3}, jc.ShapeMismatch),
    ],
)
def test_invalid_input_raises_jacomp_errors(scara, foot, change, error):
    with pytest.raises(error):
        certificate(scara, [foot], **{"q": scara.q0, **GOOD, **change})


def test_k_zero_at_a_singularity_raises(scara, foot):
    with pytest.raises(jc.SingularJacobian):
        certificate(scara, [foot], q=np.zeros(4), **{**GOOD, "k": 0.0})


def test_floating_base_is_refused(scara):
    floating = jc.load_urdf(scara.source, floating_base=True)
    task = jc.FrameTask(floating, "foot", axes="xy")
    with pytest.raises(jc.RobotModelError, match="fixed-base"):
        certificate(floating, [task], q=floating.q0, **GOOD)
    with pytest.raises(jc.JacompError):
        largest_stable_gain(floating, [task], q=floating.q0, K_P=2000.0, K_D=90.0, gain_d=0.1)


def test_largest_stable_gain_needs_a_bracket(scara, foot):
    args = {"q": scara.q0, "gain_d": 0.1, **scara_gains()}
    with pytest.raises(jc.InvalidBracket, match="stable up to"):
        largest_stable_gain(scara, [foot], low=1.0, high=10.0, **args)
    with pytest.raises(jc.InvalidBracket, match="already unstable"):
        largest_stable_gain(scara, [foot], low=100.0, high=200.0, **args)
    with pytest.raises(jc.InvalidParameter):
        largest_stable_gain(scara, [foot], low=10.0, high=1.0, **args)
    with pytest.raises(jc.InvalidParameter):
        largest_stable_gain(scara, [foot], tolerance=0.0, **args)


def test_all_names_exist():
    import jacomp.analysis.stability as stability

    assert all(hasattr(stability, name) for name in stability.__all__)
