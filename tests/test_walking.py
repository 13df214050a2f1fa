"""The walking compensator: estimation, continuity, the swing constraint, the laws, the options."""

import json
import math
import warnings

import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc
from jacomp.cli import main
from jacomp.sim import JointPD, ModelErrors, MujocoPlant, Push, Slope
from jacomp.sim.playback import play
from jacomp.sim.sensors import Measurement, SensorModel, Sensors
from jacomp.trajectory.files import write_trajectory
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import generate_gait
from jacomp.walking import (
    FEEDBACKS,
    FeedbackGains,
    FeedbackLaw,
    GainWarning,
    GroundTruth,
    Phase,
    StateEstimator,
    StepAdjustment,
    SwingOffset,
    WalkingCompensator,
    WalkPlan,
    capture_adjustment,
)
from jacomp.walking.applications import PUSH_GAIT, PUSH_STEP, run_application
from jacomp.walking.safety import gain_onset

WALKS = {
    "biped17": GaitParameters(steps=3, length=0.06),
    "talos": GaitParameters(steps=3, length=0.1, duration=0.8, double_support=0.2, clearance=0.05),
    "g1": GaitParameters(steps=3, length=0.06),
}


@pytest.fixture(scope="module")
def walks():
    cache = {}

    def walk(name):
        if name not in cache:
            robot = jc.load_robot(name)
            cache[name] = robot, generate_gait(robot, WALKS[name]).trajectory
        return cache[name]

    return walk


@pytest.fixture(scope="module")
def biped_run(walks):
    """A compensated biped17 walk (com law) with its log."""
    robot, trajectory = walks("biped17")
    walker = WalkingCompensator(robot, trajectory)
    return robot, trajectory, walker, play(robot, trajectory, JointPD(robot), walker=walker)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(WALKS))
@pytest.mark.parametrize("feedback", FEEDBACKS)
def test_compensated_nominal_walks_stay_up(walks, name, feedback):
    robot, trajectory = walks(name)
    result = play(
        robot, trajectory, JointPD(robot), walker=WalkingCompensator(robot, trajectory, feedback=feedback)
    )
    assert not result.fell
    assert result.com_error_max < 0.05  # m: the plant's true CoM stays near the plan
    assert result.base_error_final < 0.06


@pytest.mark.slow
def test_landing_attitude_on_a_nominal_walk(walks):
    robot, trajectory = walks("biped17")
    gains = FeedbackGains.for_robot(robot, landing_gain=5.0)
    result = play(
        robot, trajectory, JointPD(robot), walker=WalkingCompensator(robot, trajectory, gains=gains)
    )
    assert not result.fell
    assert result.com_error_max < 0.05


class _RecordingWalker(WalkingCompensator):
    """Records what the walker adds to its compensator's command (the foot damping's yield)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.added = []

    def step(self, k, **signals):
        result = super().step(k, **signals)
        self.added.append(result.q_d - result.correction.q_d)
        return result


@pytest.mark.slow
def test_foot_damping_moves_only_the_ankles_and_keeps_the_limits(walks):
    robot, trajectory = walks("g1")
    offsets = tuple(0.01 * np.sin(np.arange(robot.n_joints)))  # rad: the soles near their edges
    runs, added = {}, {}
    for damping in (0.0, 100.0):
        gains = FeedbackGains.for_robot(robot, foot_damping=damping)
        walker = _RecordingWalker(robot, trajectory, gains=gains)
        plant = MujocoPlant(robot, errors=ModelErrors(encoder_offset=offsets))
        runs[damping] = play(robot, trajectory, JointPD(robot), plant=plant, walker=walker, settle=0.0)
        assert not runs[damping].fell
        added[damping] = np.abs(walker.added).max(axis=0)  # (n,), rad: the largest yield per joint
    np.testing.assert_array_equal(added[0.0], 0.0)
    limits = jc.JointLimits(robot)
    q_d = runs[100.0].log.q_d
    assert np.all((q_d >= limits.lower - 1e-12) & (q_d <= limits.upper + 1e-12))
    changed = {robot.joint_names[j] for j in np.flatnonzero(added[100.0] > 1e-4)}
    assert changed and all("ankle" in name for name in changed), changed
    assert runs[100.0].edge_fraction <= runs[0.0].edge_fraction


@pytest.mark.slow
def test_estimated_base_and_zmp_follow_the_ground_truth(biped_run):
    _, _, _, result = biped_run
    log = result.log
    base = log.walk.base_est - log.base
    assert np.abs(base).max() < 0.005  # m over the whole walk: leg odometry and the IMU
    error = np.linalg.norm(log.walk.zmp_meas - log.contact.zmp, axis=1)
    measured = np.isfinite(error)
    assert measured.mean() > 0.95
    assert np.median(error[measured]) < 0.002  # m: the F/T sensors against the contact forces
    assert np.percentile(error[measured], 95) < 0.005


@pytest.mark.slow
def test_estimator_state_against_the_plant_at_rest_and_on_a_slope(walks):
    robot, trajectory = walks("biped17")
    plant = MujocoPlant(robot, errors=ModelErrors(slope=Slope(math.radians(3), "left")))
    plant.place(trajectory.configurations(robot)[0])
    sensors = Sensors(plant, T=trajectory.T)
    walker = WalkingCompensator(robot, trajectory)
    walker.reset()
    state = walker.estimator.update(sensors.read(), 0)
    q_true, v_true = plant.state()
    R_true = pin.Quaternion(q_true[6], *q_true[3:6]).toRotationMatrix()
    R_est = pin.Quaternion(state.q[6], *state.q[3:6]).toRotationMatrix()
    assert np.linalg.norm(pin.log3(R_true.T @ R_est)) < 1e-6  # the IMU's attitude
    np.testing.assert_allclose(state.q[robot.idx_q], q_true[robot.idx_q], atol=1e-12)
    # leg odometry: the start configuration's sole where the plant has it, on the slope
    np.testing.assert_allclose(state.q[:3], q_true[:3], atol=0.01)
    np.testing.assert_allclose(state.com, plant.centre_of_mass(), atol=0.01)
    np.testing.assert_allclose(state.v[:3], v_true[:3], atol=1e-3)  # at rest


@pytest.mark.slow
def test_q_d_is_continuous_across_support_switches(biped_run):
    _, trajectory, _, result = biped_run
    log = result.log
    support = log.walk.support
    switches = np.flatnonzero(np.diff(support) != 0) + 1
    assert len(switches) == WALKS["biped17"].steps - 1
    q_d = log.q_d
    q_t = trajectory.q[: len(q_d)]
    jump = np.abs(np.diff(q_d - q_t, axis=0)).max(axis=1)  # change of Δq per sample, rad
    assert jump[switches - 1].max() < 1e-3
    assert jump.max() < 5e-3


@pytest.mark.slow
def test_the_other_sole_follows_its_planned_motion(biped_run):
    robot, trajectory, _, result = biped_run
    log, model = result.log, robot.model
    data = model.createData()
    ids = [robot.frame_id(robot.frame(f"{s}_sole")) for s in ("left", "right")]
    q_plan = trajectory.configurations(robot)
    worst = 0.0
    for k in range(0, len(log), 10):
        stance = int(log.walk.support[k])

        def relative(q, stance=stance):
            pin.framesForwardKinematics(model, data, q)
            return data.oMf[ids[stance]].actInv(data.oMf[ids[1 - stance]]).translation

        planned = q_plan[int(log.walk.plan_sample[k])]  # the plan's sample the command followed
        q_d = planned.copy()
        q_d[robot.idx_q] = log.q_d[k]
        worst = max(worst, float(np.linalg.norm(relative(q_d) - relative(planned))))
    assert worst < 1e-3  # m: the correction moves the CoM, not the swing foot


@pytest.mark.slow
def test_the_com_law_moves_the_com_forward_uphill(walks):
    """Sec. II: on a slope the CoM is shifted forward uphill by the compensation."""
    robot, trajectory = walks("biped17")
    slope = ModelErrors(slope=Slope(math.radians(3), "up"))
    runs = {}
    for name in ("open", "com"):
        walker = WalkingCompensator(robot, trajectory, feedback="com") if name == "com" else None
        runs[name] = play(
            robot, trajectory, JointPD(robot), plant=MujocoPlant(robot, errors=slope), walker=walker
        )
    log = runs["com"].log
    # the CoM relative to the stance sole, gravity-aligned: the plan's, within 5 mm on average
    walking = log.t > 2.5
    error = (log.walk.com_est[:, 0] - log.walk.com_plan[:, 0])[walking]
    assert abs(error.mean()) < 0.005
    assert log.walk.offset[walking, 0].mean() > 0.015  # m: forward, about h sin 3° = 23 mm
    assert runs["com"].com_error_max < runs["open"].com_error_max


@pytest.mark.parametrize("feedback", FEEDBACKS)
def test_the_standing_filter_stops_at_the_weight_shift_for_the_com_law_only(feedback):
    law = FeedbackLaw(feedback, FeedbackGains(), omega=4.0, T=0.004)
    residual = np.array([0.01, -0.02])  # measured CoM and ZMP 1 and 2 cm off the plan
    zero = np.zeros(2)
    signals = dict(com_plan=zero, com_velocity_plan=zero, zmp_plan=zero, com=residual)
    square = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])  # the soles, for dcm
    signals |= dict(com_velocity=zero, zmp=residual, support=square)
    for _ in range(100):  # standing, the plan still: d follows the residual
        law.reference(Phase(0, False, False, False), **signals)
    still = law.offset.copy()
    assert np.all(still * residual < 0)  # o = -d, toward cancelling the residual
    for _ in range(100):  # the plan's CoM has started the weight shift
        law.reference(Phase(0, False, False, True), **signals)
    if feedback == "com":
        np.testing.assert_array_equal(law.offset, still)
    else:
        assert np.all(np.abs(law.offset) > np.abs(still))


@pytest.mark.slow
def test_posture_task_returns_dq_to_zero(walks):
    robot, _trajectory = walks("biped17")
    stack = jc.Compensator(
        robot,
        [jc.ComTask(robot, axes="xy")],
        [jc.Constraint(jc.FrameTask(robot, "right_sole", axes="xyz", angular_axes="xyz"))],
        support="left_sole",
        posture_gain=2.0,
    )
    dq = np.zeros(robot.n_joints)
    dq[robot.joint_names.index("left_elbow")] = 0.2  # the arms are free of both tasks
    stack.reset(dq=dq)
    q = robot.q0.copy()
    for _ in range(250):  # 1 s at 4 ms: e^-2 ≈ 0.135
        correction = stack.step(
            q_t=robot.joints(robot.q0), v_t=np.zeros(robot.n_joints), q_a=q, v_a=np.zeros(robot.nv)
        )
    elbow = correction.dq[robot.joint_names.index("left_elbow")]
    assert 0.2 * 0.10 < elbow < 0.2 * 0.17


@pytest.mark.slow
def test_walk_plan_needs_the_plan_columns(walks):
    _robot, trajectory = walks("biped17")
    bare = jc.trajectory.files.Trajectory(
        t=trajectory.t, joint_names=trajectory.joint_names, q=trajectory.q, base=trajectory.base
    )
    with pytest.raises(jc.TrajectoryFormatError, match="plan_com_x"):
        WalkPlan.of(bare)
    plan = WalkPlan.of(trajectory)
    assert len(plan.single_support_midpoints()) == WALKS["biped17"].steps


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"gain_p": 0.0}, "gain_p"),
        ({"learning_rate": 1.5}, "learning_rate"),
        ({"lateral_learning_rate": -0.1}, "lateral_learning_rate"),
        ({"offset_limit": math.inf}, "offset_limit"),
        ({"posture_gain": math.nan}, "posture_gain"),
        ({"landing_gain": -1.0}, "landing_gain"),
        ({"foot_damping": -1.0}, "foot_damping"),
    ],
)
def test_bad_gains_are_refused(kwargs, match):
    with pytest.raises(jc.InvalidParameter, match=match):
        FeedbackGains(**kwargs)


@pytest.mark.slow
def test_bad_feedback_and_unknown_keys(walks):
    robot, trajectory = walks("biped17")
    with pytest.raises(jc.InvalidParameter, match="com, zmp, dcm"):
        WalkingCompensator(robot, trajectory, feedback="lqr")
    with pytest.raises(jc.InvalidParameter, match="unknown gains gain_x"):
        FeedbackGains.for_robot(robot, gain_x=1.0)


@pytest.mark.slow
def test_a_gain_above_the_safe_limit_warns(walks, tmp_path):
    robot, trajectory = walks("biped17")
    limited = jc.Robot(
        name=robot.name,
        model=robot.model,
        urdf_xml=robot.urdf_xml,
        floating_base=True,
        q0=robot.q0,
        frames=robot.frames,
        sole_size=robot.sole_size,
        control=robot.control,
        walking={**robot.walking, "safe_learning_rate": 0.5},
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FeedbackGains.for_robot(limited, learning_rate=0.4)
    with pytest.warns(GainWarning, match="above its measured safe limit 0.5"):
        FeedbackGains.for_robot(limited, learning_rate=0.8)
    with pytest.warns(GainWarning):
        WalkingCompensator(limited, trajectory, gains=FeedbackGains(learning_rate=0.9))


def test_unknown_walking_key_in_a_description(tmp_path):
    source = jc.models.description._data_dir() / "biped17.toml"
    text = source.read_text().replace('urdf = "biped17.urdf"', f'urdf = "{source.parent / "biped17.urdf"}"')
    path = tmp_path / "biped.toml"
    path.write_text(text + "\n[walking.extra]\n")
    with pytest.raises(jc.RobotModelError, match=r"\[walking\] extra must be a finite number"):
        jc.load_robot(path)
    path.write_text(text.replace("offset_limit = 0.03", "offset_limit = 0.03\nbogus = 1.0"))
    robot = jc.load_robot(path)
    with pytest.raises(jc.RobotModelError, match="unknown \\[walking\\] key 'bogus'"):
        FeedbackGains.for_robot(robot)


@pytest.mark.slow
def test_ground_truth_and_noisy_delayed_sensors_run(walks):
    robot, trajectory = walks("biped17")
    plant = MujocoPlant(robot)
    truth = WalkingCompensator(robot, trajectory, estimator=GroundTruth(robot, plant))
    assert not play(robot, trajectory, JointPD(robot), plant=plant, walker=truth).fell
    plant = MujocoPlant(robot)
    noisy = Sensors(
        plant,
        T=trajectory.T,
        model=SensorModel(
            encoder_noise=1e-4, gyro_noise=1e-3, force_noise=0.5, torque_noise=0.02, delay=0.004
        ),
        seed=3,
    )
    result = play(
        robot,
        trajectory,
        JointPD(robot),
        plant=plant,
        walker=WalkingCompensator(robot, trajectory),
        sensors=noisy,
    )
    assert not result.fell
    with pytest.raises(jc.InvalidParameter, match="multiple of the sample period"):
        Sensors(plant, T=trajectory.T, model=SensorModel(delay=0.003))


@pytest.mark.slow
def test_onset_by_bisection(walks):
    robot, trajectory = walks("biped17")
    onset = gain_onset(robot, trajectory, gain="learning_rate", upper=1.0, seeds=1, iterations=1)
    assert onset.safe == 1.0 and onset.unsafe is None and onset.tested == ((1.0, 0, 1),)
    # Γ_P T = 4 makes the CoM task's own discrete loop unstable: a fall, then a safe half
    onset = gain_onset(robot, trajectory, gain="gain_p", upper=1000.0, seeds=2, iterations=1)
    assert onset.tested[0] == (1000.0, 1, 1)  # stopped at the first fall
    assert onset.unsafe is not None and onset.safe < onset.unsafe
    with pytest.raises(jc.InvalidParameter, match="unknown gain"):
        gain_onset(robot, trajectory, gain="k", upper=1.0)


@pytest.mark.slow
def test_cli_play_compensated_with_summary(walks, tmp_path, capsys):
    _robot, trajectory = walks("biped17")
    walk = write_trajectory(trajectory, tmp_path / "walk.csv")
    summary, log = tmp_path / "summary.json", tmp_path / "log.csv"
    code = main(
        [
            "play",
            "biped17",
            str(walk),
            "--compensate",
            "com",
            "--backend",
            "python",  # the reference path through the CLI; the other walks run on the default
            "--slope",
            "2",
            "--stance-from",
            "force",
            "--foot-damping",  # D / K_P = 0.05 s with biped17's K_P 2000 N m/rad
            "100",
            "--summary",
            str(summary),
            "--log",
            str(log),
        ]
    )
    assert code == 0
    figures = json.loads(summary.read_text())
    assert figures["fell"] is False and figures["fall_time"] is None
    for key in (
        "worst_zmp_margin",
        "median_zmp_margin",
        "com_error_max",
        "base_error_final",
        "real_time_factor",
    ):
        assert isinstance(figures[key], float)
    header = log.read_text().splitlines()[0].split(",")
    for column in (
        "com_plan_x",
        "com_est_y",
        "zmp_meas_x",
        "zmp_plan_y",
        "dcm_x",
        "dcm_plan_y",
        "support",
        "condition",
    ):
        assert column in header
    assert main(["play", "biped17", str(walk), "--compensate", "lqr"]) == 2
    assert "invalid choice: 'lqr'" in capsys.readouterr().err
    assert main(["play", "biped17", str(walk), "--compensate", "com", "--backend", "fortran"]) == 2
    assert "--backend: invalid choice: 'fortran' (choose from 'python', 'core')" in capsys.readouterr().err
    assert main(["play", "biped17", str(walk), "--compensate", "com", "--learning-rate", "2"]) == 2
    assert "--learning-rate: 2 is outside its valid range [0, 1]" in capsys.readouterr().err
    argv = ["play", "biped17", str(walk), "--compensate", "com", "--ground-truth", "--stance-from", "force"]
    assert main(argv) == 2
    assert "--stance-from is for the sensors' estimator; --ground-truth has none" in capsys.readouterr().err


@pytest.mark.slow
def test_swing_leg_outward_clears_the_stance_foot(tmp_path):
    """Sec. III's 'move swing leg outwards', on a walking robot whose soles are wider than modelled."""
    result = run_application("swing-out", tmp_path)
    assert result.open_loop.log.contact.feet_touch.sum() > 50  # samples with one foot on the other
    assert result.compensated.log.contact.feet_touch.sum() == 0
    assert not result.compensated.fell
    assert {p.name for p in result.files} == {
        "swing-out-open-loop.csv",
        "swing-out-compensated.csv",
        "swing-out.json",
        "swing-out.png",
    }
    with pytest.raises(jc.InvalidParameter, match="payload, slope, swing-out, push"):
        run_application("stairs", tmp_path)


@pytest.mark.slow
def test_a_pushed_talos_steps_out_where_open_loop_falls(tmp_path):
    """Issue 12's demo: the same sideways push in mid single support; open loop falls, the
    default compensation moves the swing foot toward the push and walks on."""
    result = run_application("push", tmp_path)
    assert result.open_loop.fell and not result.compensated.fell
    walk, t = result.compensated.log.walk, result.compensated.log.t
    (push,) = result.errors.pushes
    before = walk.swing_offset[t < push.time]
    after = walk.swing_offset[(t > push.time) & (t < push.time + 0.8)]
    assert np.abs(before[:, 1]).max() < 0.02  # the unpushed steps stay within 2 cm of the plan sideways
    assert after[:, 1].min() < -0.04  # pushed to the right, the swing foot lands 4 cm or more further right
    # the soles on the ground: flat within 4° from 40 ms after each planned touchdown (the first
    # landing after the push measured 3.4°, the others at most 1.5°), and no sliding (< 1 cm;
    # 9 mm at most) but in the stance that takes the push itself (29 mm, and a roll of 6° onto its edge)
    robot, log = jc.load_robot("talos"), result.compensated.log
    plan = WalkPlan.of(result.trajectory)
    # the plan's contacts at the sample each command followed: its feet land early and it catches up
    for side, contact in zip(("left", "right"), plan.contact[:, log.walk.plan_sample.astype(int)]):
        placements = [robot.frame_placement(q, robot.frame(f"{side}_sole")) for q in log.configurations]
        edges = np.flatnonzero(np.diff(np.r_[0, contact.astype(int), 0]))
        for start, end in zip(edges[::2], edges[1::2]):
            landed = min(start + 10, end - 1)
            tilt = math.degrees(math.acos(min(1.0, placements[landed].rotation[2, 2])))
            assert tilt < 4.0, (side, start * plan.T, tilt)
            if not start * plan.T <= push.time < end * plan.T:
                xy = np.array([p.translation[:2] for p in placements[landed:end]])
                assert np.linalg.norm(xy - xy[0], axis=1).max() < 0.01, (side, start * plan.T)
    names = {p.name for p in result.files}
    assert {"push-open-loop.csv", "push-compensated.csv", "push.json", "push.png"} <= names
    gifs = names - {"push-open-loop.csv", "push-compensated.csv", "push.json", "push.png"}
    assert gifs == (set() if result.no_animation else {"push-open-loop.gif", "push-compensated.gif"})


def test_capture_adjustment_is_the_linear_inverted_pendulum_at_touchdown():
    """Δξ e^{ωτ} against the pendulum c̈ = ω² (c - p) integrated from two states to touchdown."""
    omega, tau, p = 4.7, 0.2, np.array([0.01, -0.02])

    def dcm_at_touchdown(c, cdot, steps=20000):
        dt = tau / steps
        for _ in range(steps):  # semi-implicit Euler of the linear inverted pendulum
            cdot = cdot + dt * omega**2 * (c - p)
            c = c + dt * cdot
        return c + cdot / omega

    plan = (np.array([0.03, 0.0]), np.array([0.1, -0.05]))
    pushed = (plan[0], plan[1] + np.array([0.15, 0.1]))  # a push: the same CoM, faster
    dcm = lambda c, cdot: c + cdot / omega  # noqa: E731
    shift = capture_adjustment(dcm(*pushed) - dcm(*plan), omega=omega, remaining=tau)
    np.testing.assert_allclose(shift, dcm_at_touchdown(*pushed) - dcm_at_touchdown(*plan), atol=2e-5)
    np.testing.assert_allclose(capture_adjustment(np.ones(2), omega=omega, remaining=0.0), 1.0)


def test_step_adjustment_bounds():
    bounds = StepAdjustment(dead_band=0.01, forward=0.05, outward=0.04, inward=0.02, gap=0.01)
    left_stance = dict(stance=0, planned_landing=np.array([0.06, -0.1]), sole_width=0.075)
    np.testing.assert_allclose(bounds.bound(np.array([0.005, 0.004]), **left_stance), 0.0)  # dead band
    big = bounds.bound(np.array([0.5, -0.5]), **left_stance)  # far forward and outward (to -y)
    np.testing.assert_allclose(big, [0.05, -0.04])
    # inward: never closer than the soles' width plus the gap
    near = bounds.bound(
        np.array([0.0, 0.5]), stance=0, planned_landing=np.array([0.0, -0.09]), sole_width=0.075
    )
    assert -0.09 + near[1] <= -(0.075 + 0.01) + 1e-12
    with pytest.raises(jc.InvalidParameter, match="freeze"):
        StepAdjustment(freeze=1.0)
    with pytest.raises(jc.InvalidParameter, match="lateral_horizon"):
        StepAdjustment(lateral_horizon=1.5)
    with pytest.raises(jc.InvalidParameter, match="lateral_speed"):
        StepAdjustment(lateral_speed=0.0)


def test_the_backward_and_final_gains_scale_the_shift_forward_and_backward():
    """``backward_gain`` where the DCM is behind its plan (x < 0), ``gain`` ahead of it,
    ``final_gain`` both ways on the plan's last step, ``lateral_gain`` sideways always; with the
    current capture point (horizon 0) the shift is the gain times Δξ."""
    asymmetric = StepAdjustment(gain=0.5, backward_gain=1.0, final_gain=0.8, lateral_gain=0.4)
    at = dict(omega=3.3, remaining=0.3)
    ahead, behind = np.array([0.04, 0.02]), np.array([-0.04, -0.02])
    np.testing.assert_allclose(asymmetric.shift(ahead, **at), [0.02, 0.008])
    np.testing.assert_allclose(asymmetric.shift(behind, **at), [-0.04, -0.008])
    np.testing.assert_allclose(asymmetric.shift(ahead, **at, final=True), [0.032, 0.008])
    np.testing.assert_allclose(asymmetric.shift(behind, **at, final=True), [-0.032, -0.008])
    plain = StepAdjustment(gain=0.5)
    for final in (False, True):
        np.testing.assert_allclose(plain.shift(behind, **at, final=final), [-0.02, -0.01])
    for name in ("backward_gain", "final_gain"):
        with pytest.raises(jc.InvalidParameter, match=name):
            StepAdjustment(**{name: -0.5})


def test_the_swing_offset_moves_no_faster_than_its_speed_on_each_axis():
    T, speed = 0.004, (1.0, 0.25)
    for target, rate in (([1.0, 0.0], [1.0, 0.0]), ([0.0, 1.0], [0.0, 0.25])):
        offset = SwingOffset()
        offset.lift_off()
        value, velocity = offset.update(progress=0.5, target=np.array(target), T=T, speed=speed)
        np.testing.assert_allclose(velocity, rate, atol=1e-12)
        np.testing.assert_allclose(value, np.array(rate) * T, atol=1e-15)
    # a diagonal jump: inside the ellipse of the two speeds, along the jump's direction
    offset = SwingOffset()
    offset.lift_off()
    _, velocity = offset.update(progress=0.5, target=np.array([1.0, 1.0]), T=T, speed=speed)
    assert math.isclose((velocity[0] / speed[0]) ** 2 + (velocity[1] / speed[1]) ** 2, 1.0)
    assert math.isclose(velocity[0], velocity[1])
    # no limit: the quintic's value at τ = 0.5 in one sample
    offset = SwingOffset()
    offset.lift_off()
    value, _ = offset.update(progress=0.5, target=np.array([1.0, 1.0]), T=T)
    np.testing.assert_allclose(value, 0.5)


@pytest.mark.slow
def test_no_step_adjustment_without_a_disturbance(walks):
    robot, trajectory = walks("biped17")
    walker = WalkingCompensator(robot, trajectory, stepping=StepAdjustment())
    result = play(robot, trajectory, JointPD(robot), walker=walker)
    assert not result.fell
    offset = np.linalg.norm(result.log.walk.swing_offset, axis=1)
    assert offset.max() < 2e-3  # m: the dead band holds it at (nearly) zero on a nominal walk


@pytest.mark.slow
def test_the_final_gain_is_the_plans_last_step_only(walks):
    """The walker asks for the shift of the plan's last single support with ``final``, and for
    no other step's (a nominal biped17 walk, without catch-up: the plan's sample is the loop's)."""
    robot, trajectory = walks("biped17")
    sample, flags = [0], {}

    class Recording(StepAdjustment):
        def shift(self, dcm_error, *, omega, remaining, final=False):
            flags[sample[0]] = final
            return super().shift(dcm_error, omega=omega, remaining=remaining, final=final)

    walker = WalkingCompensator(robot, trajectory, stepping=Recording(final_gain=1.0))
    step = walker.step

    def recorded(k, **inputs):
        sample[0] = k
        return step(k, **inputs)

    walker.step = recorded
    assert not play(robot, trajectory, JointPD(robot), walker=walker).fell
    single = np.flatnonzero(~walker.plan.contact.all(axis=0))
    last = single[np.flatnonzero(np.diff(single) > 1)[-1] + 1]  # the last single support's first sample
    finals = sorted(k for k, final in flags.items() if final)
    assert finals and finals[0] == last and all(not final for k, final in flags.items() if k < last)


@pytest.mark.slow
def test_half_the_shift_keeps_talos_nominal_steps(walks):
    """Talos's servos yield under a single support's load the same way at every step, and its DCM
    at the end of each swing lags its command by 2-3 cm: at the full capture-point shift its steps
    shorten by up to 17 mm on a nominal walk; at half the shift they stay within a few mm of the
    plan (Talos's default takes the whole shift backward, and its steps shorten as much)."""
    robot, trajectory = walks("talos")
    offsets = {}
    for gain in (1.0, 0.5):
        walker = WalkingCompensator(robot, trajectory, stepping=StepAdjustment(gain=gain, catch_up=2))
        result = play(robot, trajectory, JointPD(robot), walker=walker)
        assert not result.fell
        offsets[gain] = np.abs(result.log.walk.swing_offset[:, 0]).max()
    assert offsets[0.5] < 0.008  # m
    assert offsets[1.0] > 0.012  # m


@pytest.mark.slow
def test_the_plan_keeps_the_loops_clock_without_a_disturbance(walks):
    """biped17's feet land on time on a nominal walk: catching up moves its plan by one sample at
    most, and without catch-up the plan is the loop's clock."""
    robot, trajectory = walks("biped17")
    for catch_up, most in ((0, 0), (2, 1)):
        walker = WalkingCompensator(robot, trajectory, stepping=StepAdjustment(gain=0.7, catch_up=catch_up))
        log = play(robot, trajectory, JointPD(robot), walker=walker).log
        n = min(len(log), len(walker.plan))
        lead = log.walk.plan_sample[:n] - np.arange(n)
        assert lead.min() == 0 and lead.max() == most, catch_up


@pytest.mark.slow
def test_the_plan_catches_up_with_an_early_touchdown():
    """Pushed forward at 0.6 m/s in mid single support, biped17's swing foot lands early: with
    `StepAdjustment.catch_up` the plan plays two samples per sample from that load to its own
    touchdown and the walk goes on; without, the plan keeps the foot in the air and the walk falls."""
    robot = jc.load_robot("biped17")
    trajectory = generate_gait(robot, GaitParameters(steps=4, length=0.06)).trajectory
    plan = WalkPlan.of(trajectory)
    time = float(plan.single_support_midpoints()[1] * plan.T)
    mass = pin.computeTotalMass(robot.model)
    plant = MujocoPlant(
        robot, errors=ModelErrors(pushes=(Push.from_velocity(time=time, delta_v=(0.6, 0, 0), mass=mass),))
    )
    runs = {
        catch_up: play(
            robot,
            trajectory,
            JointPD(robot),
            plant=plant,
            walker=WalkingCompensator(
                robot, trajectory, stepping=StepAdjustment(gain=0.7, catch_up=catch_up)
            ),
        )
        for catch_up in (0, 2)
    }
    assert runs[0].fell and not runs[2].fell
    log = runs[2].log
    sample = log.walk.plan_sample.astype(int)
    rate = np.diff(sample)
    assert set(np.unique(rate)) <= {0, 1, 2}
    before = log.t <= time
    assert (sample[before] - np.flatnonzero(before)).max() <= 1  # on time (within a sample) until the push
    lead = (sample - np.arange(len(sample))).max() * plan.T
    assert 0.04 < lead < 0.3  # s: the plan ran ahead by what the foot landed early
    # every catch-up ends on a touchdown of the plan (both soles in contact, one not the sample
    # before), reached by its last double step or the single step after it
    both = plan.contact.all(axis=0)
    touchdowns = set(np.flatnonzero(both[1:] & ~both[:-1]) + 1)
    ends = np.flatnonzero((rate[:-1] == 2) & (rate[1:] != 2)) + 1
    assert len(ends) >= 1
    for end in ends:
        assert {sample[end], sample[end + 1]} & touchdowns, log.t[end]


@pytest.mark.slow
def test_a_slope_is_not_stepped_on(walks):
    """A slope's steady DCM offset is the learnt CoM offset's to absorb, not the steps'."""
    robot, trajectory = walks("talos")
    plant = MujocoPlant(robot, errors=ModelErrors(slope=Slope(math.radians(3), "up")))
    offsets = {}
    for steady_time in (0.0, StepAdjustment().steady_time):
        walker = WalkingCompensator(robot, trajectory, stepping=StepAdjustment(steady_time=steady_time))
        result = play(robot, trajectory, JointPD(robot), plant=plant, walker=walker)
        offsets[steady_time] = np.linalg.norm(result.log.walk.swing_offset, axis=1).max()
    assert offsets[0.0] > 0.01  # m: stepping on all of it moves the steps
    assert offsets[StepAdjustment().steady_time] < 0.5 * offsets[0.0]


def test_stepping_from_the_description_and_its_overrides(walks, tmp_path):
    robot, trajectory = walks("biped17")
    own = StepAdjustment(gain=0.7, catch_up=2)  # its own table
    assert WalkingCompensator(robot, trajectory).stepping == own
    source = jc.models.description._data_dir() / "biped17.toml"
    text = source.read_text().replace('urdf = "biped17.urdf"', f'urdf = "{source.parent / "biped17.urdf"}"')
    text = text.replace("stepping = {gain = 0.7, catch_up = 2}\n", "")
    path = tmp_path / "biped.toml"
    path.write_text(text)
    robot = jc.load_robot(path)
    assert WalkingCompensator(robot, trajectory).stepping is None  # no [walking] stepping: none
    path.write_text(text.replace("[walking]", "[walking]\nstepping = true"))
    stepper = jc.load_robot(path)
    assert WalkingCompensator(stepper, trajectory).stepping == StepAdjustment()
    assert WalkingCompensator(stepper, trajectory, stepping=False).stepping is None
    custom = StepAdjustment(gain=0.5)
    assert WalkingCompensator(robot, trajectory, stepping=custom).stepping is custom
    assert WalkingCompensator(robot, trajectory, stepping=True).stepping == StepAdjustment()
    with pytest.raises(jc.InvalidParameter, match="StepAdjustment, True, False or None"):
        WalkingCompensator(robot, trajectory, stepping="yes")
    path.write_text(text.replace("[walking]", "[walking]\nstepping = 1"))
    with pytest.raises(jc.RobotModelError, match=r"\[walking\] stepping must be true, false or a table"):
        jc.load_robot(path)
    # a table of StepAdjustment fields: the robot's own bounds, checked when a walker is built
    path.write_text(text.replace("[walking]", "[walking]\nstepping = {forward = 0.12, horizon = 0.5}"))
    tuned = WalkingCompensator(jc.load_robot(path), trajectory).stepping
    assert tuned == StepAdjustment(forward=0.12, horizon=0.5)
    assert WalkingCompensator(jc.load_robot(path), trajectory, stepping=True).stepping == tuned
    for table, message in (
        (
            "{forwards = 0.1}",
            r"unknown \[walking.stepping\] field forwards; valid: gain, backward_gain, final_gain, "
            "lateral_gain",
        ),
        ("{horizon = 2.0}", r"\[walking.stepping\]: step adjustment horizon must be in \[0, 1\]"),
        (
            "{catch_up = 1.5}",
            r"\[walking.stepping\]: step adjustment catch_up must be a whole number in \[0, 10\]",
        ),
    ):
        path.write_text(text.replace("[walking]", f"[walking]\nstepping = {table}"))
        with pytest.raises(jc.RobotModelError, match=message):
            WalkingCompensator(jc.load_robot(path), trajectory)
    path.write_text(text.replace("[walking]", '[walking]\nstepping = {forward = "far"}'))
    with pytest.raises(jc.RobotModelError, match=r"\[walking\] stepping.forward must be a finite number"):
        jc.load_robot(path)


@pytest.mark.parametrize("source", ["plan", "force"])
def test_the_estimators_stance_sole_is_the_plans_or_the_loaded_one(source):
    """Odometry holds the stance sole at rest: the plan's left, or with stance="force" the right
    once the F/T sensors say it bears the robot; a bent left knee then moves the other sole."""
    robot = jc.load_robot("biped17")
    estimator = StateEstimator(robot, stance=source)
    estimator.reset(robot.q0, 0)
    weight = 9.81 * sum(i.mass for i in robot.model.inertias)
    wrenches = np.zeros((2, 6))
    wrenches[1, 2] = weight  # all on the right sole
    joints = robot.joints(robot.q0)
    imu = np.array([*robot.q0[3:6], robot.q0[6]])
    zero = np.zeros(robot.n_joints)
    before = estimator.update(Measurement(0.0, joints, zero, imu, np.zeros(3), np.zeros(3), wrenches), 0)
    bent = joints.copy()
    bent[robot.joint_names.index("left_knee")] += 0.2
    after = estimator.update(Measurement(0.0, bent, zero, imu, np.zeros(3), np.zeros(3), wrenches), 0)
    held, moved = (0, 1) if source == "plan" else (1, 0)
    np.testing.assert_allclose(after.soles[held].translation, before.soles[held].translation, atol=1e-12)
    assert np.linalg.norm(after.soles[moved].translation - before.soles[moved].translation) > 0.01
    with pytest.raises(jc.InvalidParameter, match="plan, force"):
        StateEstimator(robot, stance="feet")


@pytest.mark.slow
def test_odometry_from_the_loaded_sole_follows_a_pushed_talos():
    """Pushed toward its stance foot with wide steps allowed, Talos lands a foot before the plan
    says: odometry from the plan's stance sole runs away, from the loaded sole it does not."""
    robot = jc.load_robot("talos")
    trajectory = generate_gait(robot, PUSH_GAIT).trajectory
    plan = WalkPlan.of(trajectory)
    middle = plan.single_support_midpoints()[PUSH_STEP - 1]
    toward = 1.0 if plan.support[middle] == 0 else -1.0  # +y is toward a left stance foot
    mass = sum(i.mass for i in robot.model.inertias)
    push = Push.from_velocity(time=middle * plan.T, delta_v=(0.0, 0.4 * toward, 0.0), mass=mass)
    errors = {}
    for source in ("plan", "force"):
        plant = MujocoPlant(robot, errors=ModelErrors(pushes=(push,)))
        walker = WalkingCompensator(
            robot,
            trajectory,
            stepping=StepAdjustment(outward=0.25, lateral_gain=1.0),
            estimator=StateEstimator(robot, stance=source),
        )
        log = play(robot, trajectory, JointPD(robot), plant=plant, walker=walker).log
        upright = slice(0, len(log) - 250)  # up to 1 s before the end (the fall, if any)
        errors[source] = np.abs(log.walk.base_est - log.base)[upright, :2].max()
    assert errors["plan"] > 0.08  # m
    assert errors["force"] < 0.03
