import numpy as np
import pinocchio as pin
import pytest
from conftest import random_configuration

import jacomp as jc


def _support_held(robot: jc.Robot, q: np.ndarray, support: str, joints: np.ndarray) -> np.ndarray:
    """The configuration with joint angles ``joints`` whose base keeps ``support`` where it is at q."""
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id(support)
    pin.framesForwardKinematics(model, data, q)
    world_support = data.oMf[fid].copy()
    moved = robot.configuration(joints, base=pin.SE3ToXYZQUAT(pin.SE3.Identity()))
    pin.framesForwardKinematics(model, data, moved)
    base_support = data.oMf[fid]
    base = world_support * base_support.inverse()
    return robot.configuration(joints, base=pin.SE3ToXYZQUAT(base))


def test_floating_base_jacobian_acts_through_the_joints_with_the_support_held(talos, rng):
    """J = J_j - J_b S_b^-1 S_j against finite differences with the base solved from the support."""
    tasks = [
        jc.ComTask(talos, axes="xyz"),
        jc.FrameTask(talos, "right_sole_link", axes="xyz", angular_axes="z"),
    ]
    stack = jc.TaskStack(talos, tasks, support="left_sole_link")
    eps = 1e-6
    for _ in range(2):
        q = random_configuration(talos, rng, spread=0.2)
        J = stack.jacobian(q)
        assert J.shape == (7, talos.n_joints)
        joints = talos.joints(q)
        fd = np.empty_like(J)
        for i in range(talos.n_joints):
            step = np.zeros(talos.n_joints)
            step[i] = eps
            plus = _support_held(talos, q, "left_sole_link", joints + step)
            minus = _support_held(talos, q, "left_sole_link", joints - step)
            com = (talos.com(plus) - talos.com(minus)) / (2 * eps)
            fp = talos.frame_placement(plus, "right_sole_link")
            fm = talos.frame_placement(minus, "right_sole_link")
            sole = (fp.translation - fm.translation) / (2 * eps)
            yaw = pin.log3(fp.rotation @ fm.rotation.T)[2] / (2 * eps)
            fd[:, i] = np.concatenate([com, sole, [yaw]])
        np.testing.assert_allclose(J, fd, atol=1e-6)


def test_fixed_base_stack_concatenates_tasks_then_constraints(scara):
    hip = jc.FrameTask(scara, "hip", axes="xy")
    foot = jc.FrameTask(scara, "foot", axes="xy")
    stack = jc.TaskStack(scara, [hip], [jc.Constraint(foot, c=[0.1, -0.2])])
    hip.set_target([0.4, 1.0])
    stack.update(scara.q0, np.zeros(4))
    data = stack.data
    np.testing.assert_allclose(stack.J, np.vstack([hip.jacobian(data), foot.jacobian(data)]))
    np.testing.assert_allclose(stack.rhs, [5.0 * -0.1, 0.0, 0.1, -0.2], atol=1e-12)
    assert stack.labels == ("hip_x", "hip_y") and stack.constraint_labels == ("foot_x", "foot_y")


def test_gamma_d_damps_the_measured_task_velocity(scara):
    foot = jc.FrameTask(scara, "foot", axes="xy", gain_p=2.0, gain_d=0.5)
    stack = jc.TaskStack(scara, [foot])
    v = np.array([0.1, -0.2, 0.3, 0.0])
    stack.update(scara.q0, v)  # no target: holds the value, Δx_c = 0
    np.testing.assert_allclose(stack.rhs, -0.5 * (stack.J @ v), atol=1e-12)


def test_stack_errors(scara, talos):
    with pytest.raises(jc.InvalidTaskSet, match="at least one task"):
        jc.TaskStack(scara, [])
    with pytest.raises(jc.InvalidTaskSet, match="exceed the 4 joints"):
        jc.TaskStack(scara, [jc.FrameTask(scara, "foot"), jc.FrameTask(scara, "hip")])
    with pytest.raises(jc.RobotModelError, match="support"):
        jc.TaskStack(talos, [jc.ComTask(talos)])
    with pytest.raises(jc.RobotModelError, match="fixed base"):
        jc.TaskStack(scara, [jc.ComTask(scara)], support="foot")
    with pytest.raises(jc.FrameNotFound, match="left_sole_link"):
        jc.TaskStack(talos, [jc.ComTask(talos)], support="left_foot")
    other = jc.load_robot("scara4")
    with pytest.raises(jc.InvalidTaskSet, match="made for robot"):
        jc.TaskStack(scara, [jc.ComTask(other)])
