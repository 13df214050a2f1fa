"""Every task Jacobian against central finite differences on the configuration manifold."""

import numpy as np
import pinocchio as pin
import pytest
from conftest import random_configuration

import jacomp as jc
from jacomp.state import Kinematics

EPS = 1e-6


def _evaluate(task: jc.Task, q: np.ndarray):
    """A fresh Pinocchio data with the kinematics that the stack runs before tasks are evaluated."""
    model = task.robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.jacobianCenterOfMass(model, data, False)
    return data


def finite_difference_jacobian(task: jc.Task, q: np.ndarray) -> np.ndarray:
    model = task.robot.model
    columns = []
    for i in range(model.nv):
        step = np.zeros(model.nv)
        step[i] = EPS
        plus, minus = (
            _evaluate(task, pin.integrate(model, q, step)),
            _evaluate(task, pin.integrate(model, q, -step)),
        )
        if isinstance(task, jc.FrameTask):
            fid = task.frame_id
            linear = (plus.oMf[fid].translation - minus.oMf[fid].translation) / (2 * EPS)
            angular = pin.log3(plus.oMf[fid].rotation @ minus.oMf[fid].rotation.T) / (2 * EPS)
            column = np.concatenate([linear, angular])
        else:
            column = (plus.com[0] - minus.com[0]) / (2 * EPS)
        columns.append(column[task.rows])
    return np.array(columns).T


def _tasks(robot):
    frames = list(robot.frames.values())
    yield jc.ComTask(robot, axes="xyz")
    yield jc.ComTask(robot, axes="yx")
    for frame in frames:
        yield jc.FrameTask(robot, frame, axes="xyz", angular_axes="xyz")
        yield jc.FrameTask(robot, frame, axes="zx")
        yield jc.FrameTask(robot, frame, axes="", angular_axes="y")


@pytest.mark.parametrize("robot_name", ["scara", "talos"])
def test_task_jacobians_match_finite_differences(robot_name, request, rng):
    robot = request.getfixturevalue(robot_name)
    for _ in range(3):
        q = random_configuration(robot, rng)
        for task in _tasks(robot):
            jacobian = task.jacobian(_evaluate(task, q))
            assert jacobian.shape == (task.dim, robot.nv)
            np.testing.assert_allclose(
                jacobian, finite_difference_jacobian(task, q), atol=2e-6, err_msg=repr(task)
            )


def test_task_rows_and_labels(scara):
    task = jc.FrameTask(scara, "foot", axes="yx", angular_axes="z")
    assert task.labels == ("foot_y", "foot_x", "foot_rz") and task.dim == 3
    assert jc.ComTask(scara, axes="y").labels == ("com_y",)


def test_errors_are_target_minus_actual(scara):
    task = jc.FrameTask(scara, "foot", axes="xy")
    task.set_target([2.2, -0.1])
    np.testing.assert_allclose(task.error(_evaluate(task, scara.q0)), [0.2, -0.1], atol=1e-12)
    com = jc.ComTask(scara, axes="x")
    com.set_target([1.0])
    x_a = scara.com(scara.q0)[0]
    np.testing.assert_allclose(com.error(_evaluate(com, scara.q0)), [1.0 - x_a])


def test_orientation_error_is_world_rotation_vector(talos):
    task = jc.FrameTask(talos, "right_sole_link", axes="", angular_axes="xyz")
    data = _evaluate(task, talos.q0)
    placement = data.oMf[task.frame_id]
    rotation = pin.exp3(np.array([0.0, 0.05, 0.0]))
    task.set_target(pin.SE3(rotation @ placement.rotation, placement.translation))
    np.testing.assert_allclose(task.error(data), [0.0, 0.05, 0.0], atol=1e-12)
    with pytest.raises(jc.InvalidAxes, match="SE3"):
        task.set_target([0.0, 0.0, 0.0])


@pytest.mark.parametrize("axes", ["w", "xx", "", "xyzx", 3])
def test_invalid_axes(scara, axes):
    with pytest.raises(jc.InvalidAxes, match="x"):
        jc.FrameTask(scara, "foot", axes=axes)


def test_invalid_gains(scara):
    with pytest.raises(jc.InvalidGain, match="positive"):
        jc.FrameTask(scara, "foot", axes="xy", gain_p=0.0)
    with pytest.raises(jc.InvalidGain, match="non-negative"):
        jc.ComTask(scara, gain_d=-1.0)
    with pytest.raises(jc.ShapeMismatch, match="expected 2 values, got 3"):
        jc.FrameTask(scara, "foot", axes="xy", gain_p=[1.0, 2.0, 3.0])
    with pytest.raises(jc.NonFiniteValue):
        jc.ComTask(scara, gain_p=np.nan)


def test_bad_targets_leave_the_task_unchanged(scara):
    task = jc.FrameTask(scara, "foot", axes="xy")
    task.set_target([2.0, 0.0])
    with pytest.raises(jc.ShapeMismatch, match="expected 2 values, got 3"):
        task.set_target([1.0, 2.0, 3.0])
    with pytest.raises(jc.NonFiniteValue, match="index"):
        task.set_target([np.inf, 0.0])
    np.testing.assert_array_equal(task.target, [2.0, 0.0])


def test_unknown_frame(scara):
    with pytest.raises(jc.FrameNotFound, match="foot"):
        jc.FrameTask(scara, "toe")


def test_constraint_velocity(scara):
    hold = jc.Constraint(jc.FrameTask(scara, "foot", axes="xy"))
    np.testing.assert_array_equal(hold.c, [0.0, 0.0])
    move = jc.Constraint(jc.FrameTask(scara, "foot", axes="xy"), c=[0.1, 0.0])
    np.testing.assert_array_equal(move.c, [0.1, 0.0])
    with pytest.raises(jc.ShapeMismatch):
        move.set_velocity([1.0, 2.0, 3.0])
    with pytest.raises(jc.NonFiniteValue):
        move.set_velocity([np.nan, 0.0])
    np.testing.assert_array_equal(move.c, [0.1, 0.0])


class _FrameHeight(jc.Task):
    """A new task type in a few lines: the height of a frame, from its value and Jacobian."""

    def __init__(self, robot, frame):
        super().__init__(robot, rows=(2,), name=frame, labels=(f"{frame}_z",), gain_p=2.0, gain_d=0.0)
        self.frame_id = robot.frame_id(frame)

    @property
    def kinematics(self):
        return Kinematics(frames=(self.frame_id,))

    def value(self, data):
        return data.oMf[self.frame_id].translation

    def jacobian(self, data):
        return pin.getFrameJacobian(self.robot.model, data, self.frame_id, pin.LOCAL_WORLD_ALIGNED)[2:3]


def test_a_new_task_type_is_one_small_class(talos):
    q = pin.integrate(talos.model, talos.q0, 0.1 * np.ones(talos.nv))
    custom = _FrameHeight(talos, "right_sole_link")
    reference = jc.FrameTask(talos, "right_sole_link", axes="z", gain_p=2.0, gain_d=0.0)
    stacks = []
    for task in (custom, reference):
        task.set_target([0.1])
        stacks.append(jc.TaskStack(talos, [task], support="left_sole_link"))
        stacks[-1].update(q, np.zeros(talos.nv))
    np.testing.assert_allclose(stacks[0].J, stacks[1].J, atol=1e-12)
    np.testing.assert_allclose(stacks[0].rhs, stacks[1].rhs, atol=1e-12)
    assert stacks[0].state.needs == Kinematics(frames=(custom.frame_id,))


def test_kinematics_needs_are_united():
    assert Kinematics((3,), com=False).union(Kinematics((1, 3), com=True)) == Kinematics((1, 3), True)
    assert Kinematics((3,)).union(Kinematics(None)) == Kinematics(None, False)


def test_stack_buffers_and_task_velocities_are_read_only(scara):
    foot = jc.FrameTask(scara, "foot", axes="xy")
    hold = jc.Constraint(jc.FrameTask(scara, "hip", axes="x"))
    stack = jc.TaskStack(scara, [foot], [hold])
    stack.update(scara.q0, np.zeros(4))
    for array in (stack.J, stack.J_full, stack.rhs, stack.x_err, stack.xdot_d, foot.xdot_d, hold.c):
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 1.0
    foot.set_target([2.0, 0.0], xdot_d=[0.1, 0.2])
    np.testing.assert_array_equal(foot.xdot_d, [0.1, 0.2])
    hold.set_velocity(0.3)
    stack.update(scara.q0, np.zeros(4))
    assert stack.rhs[2] == 0.3  # the stack's writer reads the constraint's c in place
    np.testing.assert_array_equal(stack.state.q, scara.q0)


@pytest.mark.parametrize(
    ("option", "value"), [("gain_p", "fast"), ("gain_p", 1 + 1j), ("gain_p", 1e300), ("gain_d", 1e300)]
)
def test_gains_are_real_numbers_within_bounds(scara, option, value):
    with pytest.raises(jc.InvalidGain, match=option):
        jc.FrameTask(scara, "foot", axes="xy", **{option: value})


@pytest.mark.parametrize("value", [1e300, 1e308])
def test_an_absurd_target_is_refused(scara, value):
    task = jc.FrameTask(scara, "foot", axes="xy")
    with pytest.raises(jc.InvalidParameter, match="target"):
        task.set_target([value, 0.0])
