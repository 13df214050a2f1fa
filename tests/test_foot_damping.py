"""Foot damping: the ankle yields to a centre of pressure near an edge, on the ankle joints."""

import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc
from jacomp.models.robot import FLOATING_BASE_NV
from jacomp.walking import FootDamping
from jacomp.walking.foot_damping import COP_REGION, MAX_YIELD, RETURN_TIME

T = 0.004


@pytest.fixture(scope="module")
def g1():
    return jc.load_robot("g1")


def _wrenches(force: float, cop: tuple[float, float]) -> np.ndarray:
    """Left sole loaded with ``force`` N at ``cop`` (x, y) m in its frame; the right one free."""
    wrenches = np.zeros((2, 6))
    wrenches[0, 2] = force
    wrenches[0, 3], wrenches[0, 4] = force * cop[1], -force * cop[0]  # CoP = (-τ_y, τ_x) / F
    return wrenches


def test_no_yield_inside_the_region_and_the_rate_of_kajitas_law_outside(g1):
    damping = FootDamping(g1, damping=300.0, T=T)
    length, width = g1.sole_size
    loaded = np.array([True, False])
    inside = (0.9 * COP_REGION * length / 2, -0.9 * COP_REGION * width / 2)
    for _ in range(10):
        rate = damping.update(_wrenches(300.0, inside), np.array([300.0, 0.0]), loaded=loaded)
    np.testing.assert_array_equal(damping.value, 0.0)
    np.testing.assert_array_equal(rate, 0.0)
    toe, side = 0.01 + COP_REGION * length / 2, -(0.005 + COP_REGION * width / 2)  # beyond, toe and right
    rate = damping.update(_wrenches(300.0, (toe, side)), np.array([300.0, 0.0]), loaded=loaded)
    # Δθ̇_roll = F (p_y - p_d,y) / D, Δθ̇_pitch = -F (p_x - p_d,x) / D: toes up, right edge up
    np.testing.assert_allclose(rate[0], [300.0 * -0.005 / 300.0, -300.0 * 0.01 / 300.0], rtol=1e-12)
    np.testing.assert_array_equal(rate[1], 0.0)  # the unloaded sole


def test_returns_to_zero_unloaded_and_is_bounded(g1):
    damping = FootDamping(g1, damping=10.0, T=T)
    edge = (g1.sole_size[0], 0.0)  # far beyond the toe
    for _ in range(500):
        damping.update(_wrenches(300.0, edge), np.array([300.0, 0.0]), loaded=np.array([True, False]))
    np.testing.assert_allclose(damping.value[0], [0.0, -MAX_YIELD])
    free = np.array([False, False])
    samples = int(RETURN_TIME / T)
    for _ in range(samples):
        damping.update(np.zeros((2, 6)), np.zeros(2), loaded=free)
    np.testing.assert_allclose(damping.value[0, 1], -MAX_YIELD * (1 - T / RETURN_TIME) ** samples)
    damping.reset()
    np.testing.assert_array_equal(damping.value, 0.0)


@pytest.mark.parametrize("name", ["biped17", "talos", "g1"])
def test_the_joint_offsets_turn_each_sole_by_its_yield_relative_to_its_shank(name):
    robot = jc.load_robot(name)
    damping = FootDamping(robot, damping=100.0, T=T)
    damping.value[...] = [[0.002, -0.003], [-0.001, 0.004]]
    q_joints = robot.q0[robot.idx_q]
    offsets, rates = damping.joint_offsets(q_joints, rate=damping.value / T)
    assert np.count_nonzero(offsets) == 4  # two ankle joints per leg
    np.testing.assert_allclose(rates, offsets / T, rtol=1e-12)
    model, data = robot.model, robot.model.createData()
    for i, side in enumerate(("left", "right")):
        frame = robot.frame_id(robot.frame(f"{side}_sole"))
        shank = model.parents[model.parents[model.frames[frame].parentJoint]]

        def sole_in_shank(q_j, shank=shank, frame=frame):
            q = robot.q0.copy()
            q[robot.idx_q] = q_j
            pin.framesForwardKinematics(model, data, q)
            return data.oMi[shank].actInv(data.oMf[frame])

        turn = sole_in_shank(q_joints).actInv(sole_in_shank(q_joints + offsets))  # in the sole frame
        rotation = pin.log3(turn.rotation)
        np.testing.assert_allclose(rotation[:2], damping.value[i], atol=2e-5)  # second order in Δθ
        assert abs(rotation[2]) < 2e-5
    assert offsets.shape == (robot.nv - FLOATING_BASE_NV,)


def test_a_non_finite_wrench_raises_and_changes_nothing(g1):
    damping = FootDamping(g1, damping=100.0, T=T)
    damping.value[0] = [0.01, -0.02]
    wrenches = _wrenches(300.0, (0.0, 0.0))
    wrenches[0, 3] = np.nan
    with pytest.raises(jc.NonFiniteValue, match="left sole"):
        damping.update(wrenches, np.array([300.0, 0.0]), loaded=np.array([True, False]))
    np.testing.assert_array_equal(damping.value[0], [0.01, -0.02])


def test_bad_damping_is_refused(g1):
    with pytest.raises(jc.InvalidParameter, match="foot_damping"):
        FootDamping(g1, damping=0.0, T=T)
    with pytest.raises(jc.InvalidParameter, match="foot_damping"):
        jc.walking.FeedbackGains(foot_damping=-1.0)
