import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import generate_gait
from jacomp.trajectory.ik import WholeBodyIK


@pytest.mark.parametrize("name", ["talos", "g1"])
def test_ik_reaches_com_soles_and_trunk(name):
    robot = jc.load_robot(name)
    ik = WholeBodyIK(robot)
    left = robot.frame_placement(robot.q0, robot.frame("left_sole"))
    right = robot.frame_placement(robot.q0, robot.frame("right_sole"))
    lifted = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 0.1), right.translation + np.array([0.05, -0.01, 0.03]))
    com = robot.com(robot.q0) + np.array([0.01, 0.03, -0.01])
    trunk = pin.rpy.rpyToMatrix(0.0, 0.0, 0.05)
    result = ik.solve(robot.q0, com=com, left=left, right=lifted, trunk=trunk, support="left")
    assert result.residual < 1e-7 and result.iterations < 20
    np.testing.assert_allclose(robot.com(result.q), com, atol=1e-7)
    for target, frame in ((left, "left_sole"), (lifted, "right_sole")):
        reached = robot.frame_placement(result.q, robot.frame(frame))
        np.testing.assert_allclose(reached.translation, target.translation, atol=1e-7)
        np.testing.assert_allclose(pin.log3(reached.rotation @ target.rotation.T), 0.0, atol=1e-7)
    torso = robot.frame_placement(result.q, ik.trunk.frame).rotation
    np.testing.assert_allclose(pin.log3(torso @ trunk.T), 0.0, atol=1e-7)


def test_gaits_hold_the_descriptions_trunk_upright():
    """The G1's description names its pelvis as the trunk: its gaits keep the pelvis level."""
    g1 = jc.load_robot("g1")
    assert WholeBodyIK(g1).trunk.frame == g1.frames["trunk"] == g1.frames["base"]
    talos = jc.load_robot("talos")
    assert WholeBodyIK(talos).trunk.frame == talos.frames["torso"]
    trajectory = generate_gait(g1, GaitParameters(steps=2, length=0.06)).trajectory
    tilts = [
        pin.rpy.matrixToRpy(g1.frame_placement(q, g1.frames["base"]).rotation)[:2]
        for q in trajectory.configurations(g1)[::10]
    ]
    assert np.abs(tilts).max() < 1e-5  # rad; the torso sways through the waist instead


def test_ik_errors(scara, talos):
    with pytest.raises(jc.RobotModelError, match="fixed base"):
        WholeBodyIK(scara)
    ik = WholeBodyIK(talos)
    sole = talos.frame_placement(talos.q0, "left_sole_link")
    with pytest.raises(jc.InvalidParameter, match="left' or 'right"):
        ik.solve(talos.q0, com=talos.com(talos.q0), left=sole, right=sole, trunk=np.eye(3), support="both")
