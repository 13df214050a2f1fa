"""The MuJoCo plant against the Pinocchio model built from the same URDF."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from conftest import random_configuration

import jacomp as jc
from jacomp.sim import JointPD, ModelErrors, MujocoPlant, simulate


@pytest.fixture(scope="module")
def talos_plant(talos):
    return MujocoPlant(talos, floor=False)


@pytest.mark.slow
@pytest.mark.parametrize("robot_name", ["scara", "talos"])
def test_sites_match_pinocchio_frames(robot_name, request, rng):
    robot = request.getfixturevalue(robot_name)
    plant = request.getfixturevalue("talos_plant") if robot_name == "talos" else MujocoPlant(robot)
    data = robot.model.createData()
    for _ in range(3):
        q = random_configuration(robot, rng)
        plant.set_state(q, np.zeros(robot.nv))
        pin.framesForwardKinematics(robot.model, data, q)
        for frame in plant.site_names:
            np.testing.assert_allclose(
                plant.site_position(frame), data.oMf[robot.frame_id(frame)].translation, atol=1e-12
            )


def test_floating_base_state_round_trip_and_velocity_convention(talos, talos_plant, rng):
    q = random_configuration(talos, rng)
    v = rng.standard_normal(talos.nv)
    talos_plant.set_state(q, v)
    q_back, v_back = talos_plant.state()
    np.testing.assert_allclose(q_back, q, atol=1e-12)
    np.testing.assert_allclose(v_back, v, atol=1e-12)
    # the same twist in both libraries: compare the sole's world-frame linear velocity
    data = talos.model.createData()
    pin.forwardKinematics(talos.model, data, q, v)
    pin.updateFramePlacements(talos.model, data)
    expected = pin.getFrameVelocity(
        talos.model, data, talos.frame_id("right_sole_link"), pin.LOCAL_WORLD_ALIGNED
    )
    site = mujoco.mj_name2id(talos_plant.model, mujoco.mjtObj.mjOBJ_SITE, "right_sole_link")
    velocity = np.zeros(6)  # MuJoCo: [angular, linear], world-aligned with flag 0
    mujoco.mj_objectVelocity(talos_plant.model, talos_plant.data, mujoco.mjtObj.mjOBJ_SITE, site, velocity, 0)
    np.testing.assert_allclose(velocity[3:], expected.linear, atol=1e-10)
    np.testing.assert_allclose(velocity[:3], expected.angular, atol=1e-10)


def test_centre_of_mass_matches(talos, talos_plant, rng):
    q = random_configuration(talos, rng)
    talos_plant.set_state(q, np.zeros(talos.nv))
    root = talos_plant.model.body_rootid[1]
    np.testing.assert_allclose(talos_plant.data.subtree_com[root], talos.com(q), atol=1e-10)


def test_mass_error_in_the_plant_only(scara):
    plant = MujocoPlant(scara, errors=ModelErrors(mass_scale=1.5))
    np.testing.assert_allclose(plant.model.body_mass[1:], 1.5)
    np.testing.assert_allclose([i.mass for i in scara.model.inertias[1:]], 1.0)
    partial = MujocoPlant(scara, errors=ModelErrors(mass_scale={"pelvis": 2.0}))
    np.testing.assert_allclose(sorted(partial.model.body_mass[1:]), [1.0, 1.0, 1.0, 2.0])
    with pytest.raises(jc.FrameNotFound, match="pelvis"):
        MujocoPlant(scara, errors=ModelErrors(mass_scale={"torso": 2.0}))
    with pytest.raises(jc.InvalidParameter):
        MujocoPlant(scara, errors=ModelErrors(mass_scale=-1.0))


def test_gravity_compensation_holds_the_vertical_chain():
    robot = jc.load_robot("scara4", mount="vertical")
    sag = {}
    for compensation in ("none", "gravity"):
        plant = MujocoPlant(robot)
        log = simulate(plant, JointPD(robot, compensation=compensation), None, q_t=robot.q0, duration=1.0)
        q_final = log.q_a[-1]
        sag[compensation] = np.abs(q_final - robot.q0).max()
    assert sag["gravity"] < 1e-4 < 1e-2 < sag["none"]


def test_pd_torque_law(scara):
    pd = JointPD(scara, K_P=[1.0, 2.0, 3.0, 4.0], K_D=0.5)
    tau = pd.torque(np.ones(4), np.ones(4), np.zeros(4), np.zeros(4))
    np.testing.assert_allclose(tau, [1.5, 2.5, 3.5, 4.5])
    with pytest.raises(jc.InvalidGain, match="K_P"):
        JointPD(scara, K_P=0.0)
    with pytest.raises(jc.InvalidParameter, match="gravity"):
        JointPD(scara, compensation="full")


def test_a_run_shorter_than_one_sample_is_refused(scara):
    comp = jc.Compensator(scara, [jc.FrameTask(scara, "foot", axes="xy")], T=1.0)
    with pytest.raises(jc.InvalidParameter, match="holds no sample"):
        simulate(MujocoPlant(scara), JointPD(scara), comp, q_t=scara.q0, duration=0.02)


def test_simulate_checks_the_period(scara):
    plant = MujocoPlant(scara, timestep=0.003)
    comp = jc.Compensator(scara, [jc.FrameTask(scara, "foot", axes="xy")])
    with pytest.raises(jc.InvalidParameter, match="multiple"):
        simulate(plant, JointPD(scara), comp, q_t=scara.q0, duration=0.1)
    with pytest.raises(jc.ShapeMismatch, match="expected"):
        simulate(MujocoPlant(scara), JointPD(scara), comp, q_t=np.zeros((3, 4)), duration=0.1)


@pytest.mark.slow
def test_talos_stands_on_the_floor_under_pd(talos):
    """The free joint, the floor and the PD work together: half_sitting held for 1 s."""
    plant = MujocoPlant(talos)
    log = simulate(
        plant, JointPD(talos, K_P=3000.0, K_D=30.0), None, q_t=talos.joints(talos.q0), duration=1.0
    )
    q, _ = plant.state()
    assert len(log) == 250
    assert abs(q[2] - talos.q0[2]) < 0.05  # the base stays at standing height


def test_servo_gains_are_the_nominal_ones_times_the_gain_error(scara):
    plant = MujocoPlant(scara, actuation="position", errors=ModelErrors(servo_gain_scale=0.5))
    plant.set_servo_gains(100.0, [1.0, 2.0, 3.0, 4.0])
    K_P, K_D = plant.servo_gains
    np.testing.assert_allclose(K_P, 50.0)
    np.testing.assert_allclose(K_D, [0.5, 1.0, 1.5, 2.0])


def test_a_trajectory_plays_at_its_own_period(scara):
    from jacomp.sim.playback import play
    from jacomp.trajectory.files import Trajectory

    samples = 10
    trajectory = Trajectory(
        t=0.0025 * np.arange(samples), joint_names=scara.joint_names, q=np.tile(scara.q0, (samples, 1))
    )
    plant = MujocoPlant(scara, timestep=0.0005)
    result = play(scara, trajectory, JointPD(scara), plant=plant)
    assert len(result.log) == samples


def test_settling_times_that_are_refused(scara):
    from jacomp.sim.playback import play
    from jacomp.trajectory.files import Trajectory

    trajectory = Trajectory(
        t=0.0025 * np.arange(4), joint_names=scara.joint_names, q=np.tile(scara.q0, (4, 1))
    )
    with pytest.raises(jc.InvalidParameter, match="settle"):
        play(scara, trajectory, JointPD(scara), settle=-1.0)
    with pytest.raises(
        jc.InvalidParameter, match=r"settle = 0.001 s is shorter than the walk's sample period T = 0.0025 s"
    ):
        play(scara, trajectory, JointPD(scara), settle=0.001)


@pytest.mark.slow
def test_a_walk_starts_where_the_servos_hold_the_robot_after_settling():
    from jacomp.sim.playback import play
    from jacomp.trajectory.footsteps import GaitParameters
    from jacomp.trajectory.gait import generate_gait

    robot = jc.load_robot("biped17")
    trajectory = generate_gait(robot, GaitParameters(steps=1, length=0.06, start=0.5, end=0.5)).trajectory
    offset = np.deg2rad(1.0) * np.where(np.arange(robot.n_joints) % 2 == 0, 1.0, -1.0)
    errors = ModelErrors(encoder_offset=tuple(offset))
    q_start = trajectory.q[0]
    at_once = play(robot, trajectory, JointPD(robot), plant=MujocoPlant(robot, errors=errors), settle=0.0)
    plant = MujocoPlant(robot, errors=errors)
    settled = play(robot, trajectory, JointPD(robot), plant=plant, settle=0.5)
    # placed in the planned posture, the robot starts there; after settling it starts in the posture
    # its servos hold, the encoders' reading at the plan (within the servos' sag)
    np.testing.assert_allclose(at_once.log.q_a[0], q_start, atol=1e-9)
    assert np.abs(settled.log.q_a[0] - (q_start - offset)).max() < 0.25 * np.deg2rad(1.0)
    assert settled.log.t[0] == 0.0 and plant.time == pytest.approx(len(settled.log) * trajectory.T)
    assert (settled.settle, at_once.settle) == (0.5, 0.0) and settled.summary()["settle"] == 0.5


def test_a_log_with_nan_is_not_written(tmp_path):
    from jacomp.sim.loop import write_columns

    columns = {"t": np.array([0.0, 0.004]), "q1": np.array([0.1, np.nan]), "zmp_x": np.full(2, np.nan)}
    with pytest.raises(jc.NonFiniteValue, match=r"q1 is nan at t = 0\.004 s"):
        write_columns(tmp_path / "log.csv", columns)
    assert not (tmp_path / "log.csv").exists()
