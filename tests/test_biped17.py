"""The built-in small humanoid biped17: joints, size, mass model, sole frames, MuJoCo standing.

The numbers asserted here are those of docs/biped17.md and the URDF's header comment.
"""

import itertools
import math

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from conftest import random_configuration

import jacomp as jc
from jacomp.sim import JointPD, MujocoPlant, simulate

TOTAL_MASS = 8.0  # kg
HEIGHT = 0.80  # m, standing straight
COM_HEIGHT_Q0 = 0.443  # m, in the posture q0
SOLE_SIZE = (0.13, 0.075)  # m
HIP_SPACING = 0.10  # m, between the hip (and sole) centres
K_P, K_D = 2000.0, 20.0  # the description's [control] gains, N m/rad and N m s/rad

LEG = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
ARM = ("shoulder_pitch", "elbow")
JOINTS = (
    *(f"left_{j}" for j in LEG),
    *(f"right_{j}" for j in LEG),
    "waist_yaw",
    *(f"left_{j}" for j in ARM),
    *(f"right_{j}" for j in ARM),
)
PARENT = {
    **{f"{side}_hip_yaw": "root_joint" for side in ("left", "right")},
    **{f"{side}_{b}": f"{side}_{a}" for side in ("left", "right") for a, b in itertools.pairwise(LEG)},
    "waist_yaw": "root_joint",
    **{f"{side}_shoulder_pitch": "waist_yaw" for side in ("left", "right")},
    **{f"{side}_elbow": f"{side}_shoulder_pitch" for side in ("left", "right")},
}
AXIS = {"yaw": "RZ", "roll": "RX", "pitch": "RY", "knee": "RY", "elbow": "RY"}


@pytest.fixture(scope="module")
def biped() -> jc.Robot:
    return jc.load_robot("biped17")


@pytest.fixture(scope="module")
def plant(biped) -> MujocoPlant:
    return MujocoPlant(biped)


def _geometry(robot: jc.Robot, kind: pin.GeometryType) -> pin.GeometryModel:
    return pin.buildGeomFromUrdfString(robot.model, robot.urdf_xml, kind)


def _standing_straight(robot: jc.Robot) -> np.ndarray:
    """All joints at zero, the base raised so that the soles are at z = 0."""
    q = robot.configuration(np.zeros(robot.n_joints), base=[0, 0, 0, 0, 0, 0, 1])
    q[2] -= robot.frame_placement(q, "left_sole").translation[2]
    return q


def _z_range(geometry, placement: pin.SE3) -> tuple[float, float]:
    """Lowest and highest world z of a box or cylinder placed in the world."""
    R, z = placement.rotation, placement.translation[2]
    if hasattr(geometry, "halfSide"):
        half = float(np.abs(R[2]) @ np.asarray(geometry.halfSide))
    else:  # a cylinder along its z axis
        c = abs(R[2, 2])
        half = c * geometry.halfLength + geometry.radius * math.sqrt(max(0.0, 1.0 - c * c))
    return z - half, z + half


def _solid_inertia(obj: pin.GeometryObject, mass: float) -> pin.Inertia:
    """Inertia, in the joint frame, of a uniform solid of the given mass."""
    geometry = obj.geometry
    unit = geometry.computeMomentofInertiaRelatedToCOM() / geometry.computeVolume()
    R = obj.placement.rotation
    return pin.Inertia(mass, obj.placement.translation, mass * R @ unit @ R.T)


# -- kinematics ------------------------------------------------------------------------------
def test_seventeen_joints_in_kinematic_order(biped):
    model = biped.model
    assert biped.floating_base and biped.nq == 24 and biped.nv == 23
    assert biped.joint_names == JOINTS
    for name in JOINTS:
        jid = model.getJointId(name)
        assert model.names[model.parents[jid]] == PARENT[name], name
        kind = next(AXIS[key] for key in AXIS if key in name)
        assert model.joints[jid].shortname() == f"JointModel{kind}", name


def test_joint_limits_are_those_of_a_servo_robot(biped):
    model, iq, iv = biped.model, biped.idx_q, biped.idx_v
    lower, upper = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
    effort, velocity = model.effortLimit[iv], model.velocityLimit[iv]
    assert np.all(lower < upper)
    for q in (np.zeros(biped.n_joints), biped.joints(biped.q0)):  # straight and q0 are reachable
        assert np.all((lower <= q) & (q <= upper))
    assert lower[JOINTS.index("left_knee")] == 0.0  # no hyperextension
    assert upper[JOINTS.index("left_elbow")] == 0.0
    assert np.all((effort >= 4.0) & (effort <= 12.0)) and np.all((velocity >= 6.0) & (velocity <= 7.0))
    for name in JOINTS:
        if not name.startswith("left_"):
            continue
        left, right = JOINTS.index(name), JOINTS.index(name.replace("left_", "right_"))
        if name.endswith(("_roll", "_yaw")):  # mirrored about the sagittal plane
            assert (lower[right], upper[right]) == (-upper[left], -lower[left]), name
        else:
            assert (lower[right], upper[right]) == (lower[left], upper[left]), name
        assert effort[right] == effort[left] and velocity[right] == velocity[left]


def test_height_standing_straight(biped):
    geometry = _geometry(biped, pin.COLLISION)
    data, gdata = biped.model.createData(), geometry.createData()
    pin.updateGeometryPlacements(biped.model, data, geometry, gdata, _standing_straight(biped))
    ranges = np.array([_z_range(o.geometry, gdata.oMg[i]) for i, o in enumerate(geometry.geometryObjects)])
    assert ranges[:, 0].min() == pytest.approx(0.0, abs=1e-12)  # the soles
    assert ranges[:, 1].max() == pytest.approx(HEIGHT, abs=1e-12)  # the top of the head box


# -- mass model ------------------------------------------------------------------------------
def test_total_mass(biped):
    assert pin.computeTotalMass(biped.model) == pytest.approx(TOTAL_MASS, abs=1e-12)


def test_every_link_inertia_is_physical(biped):
    for jid in range(1, biped.model.njoints):
        inertia = biped.model.inertias[jid]
        moments = np.linalg.eigvalsh(inertia.inertia)
        assert inertia.mass > 0 and moments.min() > 0, biped.model.names[jid]
        a, b, c = moments
        assert a + b >= c and b + c >= a and a + c >= b, biped.model.names[jid]


def test_inertias_are_those_of_the_uniform_solids(biped):
    """Each link's inertia is that of its visual solids (two for the torso: trunk and head)."""
    visual = _geometry(biped, pin.VISUAL)
    for jid in range(1, biped.model.njoints):
        inertia = biped.model.inertias[jid]
        solids = [o for o in visual.geometryObjects if o.parentJoint == jid]
        if len(solids) == 1:
            expected = _solid_inertia(solids[0], inertia.mass)
        else:  # the masses of two solids follow from where their common centre of mass lies
            assert len(solids) == 2
            c1, c2 = (o.placement.translation for o in solids)
            share = float((inertia.lever - c2) @ (c1 - c2) / ((c1 - c2) @ (c1 - c2)))
            masses = share * inertia.mass, (1 - share) * inertia.mass
            np.testing.assert_allclose(masses, [2.840, 0.648], atol=1e-6)  # trunk, head (torso)
            expected = _solid_inertia(solids[0], masses[0]) + _solid_inertia(solids[1], masses[1])
        assert expected.mass == pytest.approx(inertia.mass, abs=1e-12)
        np.testing.assert_allclose(expected.lever, inertia.lever, atol=1e-9, err_msg=biped.model.names[jid])
        np.testing.assert_allclose(
            expected.inertia, inertia.inertia, atol=1e-10, err_msg=biped.model.names[jid]
        )


# -- soles and posture -----------------------------------------------------------------------
@pytest.mark.parametrize("side", ["left", "right"])
def test_sole_frame_is_the_bottom_of_the_foot_box(biped, side):
    model = biped.model
    sole = model.frames[biped.frame_id(f"{side}_sole")]
    ankle = model.getJointId(f"{side}_ankle_roll")
    assert sole.parentJoint == ankle
    (foot,) = [o for o in _geometry(biped, pin.COLLISION).geometryObjects if o.parentJoint == ankle]
    half = np.asarray(foot.geometry.halfSide)
    assert biped.sole_size == pytest.approx(SOLE_SIZE)
    np.testing.assert_allclose(2 * half[:2], SOLE_SIZE, atol=1e-12)
    assert 0.01 <= 2 * half[2] <= 0.02
    bottom = foot.placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, -half[2]]))
    np.testing.assert_allclose(sole.placement.translation, bottom.translation, atol=1e-12)
    np.testing.assert_allclose(sole.placement.rotation, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(foot.placement.rotation, np.eye(3), atol=1e-12)


def test_q0_has_bent_knees_and_the_feet_flat_and_symmetric_on_the_ground(biped):
    q = biped.joints(biped.q0)
    assert q[JOINTS.index("left_knee")] == q[JOINTS.index("right_knee")] == pytest.approx(0.7)
    left = biped.frame_placement(biped.q0, "left_sole")
    right = biped.frame_placement(biped.q0, "right_sole")
    for sole in (left, right):
        assert sole.translation[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(sole.rotation, np.eye(3), atol=1e-12)
    assert left.translation[1] == pytest.approx(-right.translation[1], abs=1e-12)
    assert left.translation[1] - right.translation[1] == pytest.approx(HIP_SPACING, abs=1e-12)
    assert left.translation[0] == pytest.approx(right.translation[0], abs=1e-12)


def test_q0_centre_of_mass_is_above_the_support_centre(biped):
    centre = (
        biped.frame_placement(biped.q0, "left_sole").translation
        + biped.frame_placement(biped.q0, "right_sole").translation
    ) / 2
    com = biped.com(biped.q0)
    assert abs(com[0] - centre[0]) < 1e-3 and abs(com[1] - centre[1]) < 1e-9
    assert com[2] == pytest.approx(COM_HEIGHT_Q0, abs=1e-3)
    assert com[2] < biped.com(_standing_straight(biped))[2] - 0.015  # the knees are bent


def test_feet_boxes_overlap_no_other_geometry(biped):
    """At q0, standing straight, and the ankles at their limits (foot against its own shank)."""
    model = biped.model
    geometry = _geometry(biped, pin.COLLISION)
    names = [o.name for o in geometry.geometryObjects]
    ankles = {model.getJointId(f"{side}_ankle_roll") for side in ("left", "right")}
    feet = [i for i, o in enumerate(geometry.geometryObjects) if o.parentJoint in ankles]
    assert len(feet) == 2
    for first, second in sorted({tuple(sorted((f, o))) for f in feet for o in range(len(names)) if o != f}):
        geometry.addCollisionPair(pin.CollisionPair(first, second))
    data, gdata = model.createData(), geometry.createData()
    postures = [biped.q0, _standing_straight(biped)]
    for pitch, roll in itertools.product((-1.0, 0.8), (-0.5, 0.5)):
        q = biped.q0.copy()
        for side in ("left", "right"):
            q[model.joints[model.getJointId(f"{side}_ankle_pitch")].idx_q] = pitch
            q[model.joints[model.getJointId(f"{side}_ankle_roll")].idx_q] = roll
        postures.append(q)
    for q in postures:
        pin.computeDistances(model, data, geometry, gdata, q)
        for pair, result in zip(geometry.collisionPairs, gdata.distanceResults, strict=True):
            assert result.min_distance > 1e-3, (names[pair.first], names[pair.second])


# -- MuJoCo ----------------------------------------------------------------------------------
def test_mujoco_total_mass_equals_pinocchio(biped, plant):
    assert plant.model.body_mass.sum() == pytest.approx(pin.computeTotalMass(biped.model), abs=1e-12)
    assert plant.model.body_mass.sum() == pytest.approx(TOTAL_MASS, abs=1e-12)


def test_mujoco_sites_and_centre_of_mass_match_pinocchio(biped, plant, rng):
    assert {"left_sole", "right_sole", "pelvis", "torso"} <= set(plant.site_names)
    data = biped.model.createData()
    for q in [biped.q0, *(random_configuration(biped, rng) for _ in range(3))]:
        plant.set_state(q, np.zeros(biped.nv))
        pin.framesForwardKinematics(biped.model, data, q)
        for frame in plant.site_names:
            site = mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_SITE, frame)
            expected = data.oMf[biped.frame_id(frame)]
            np.testing.assert_allclose(plant.data.site_xpos[site], expected.translation, atol=1e-12)
            np.testing.assert_allclose(
                plant.data.site_xmat[site].reshape(3, 3), expected.rotation, atol=1e-12
            )
        root = plant.model.body_rootid[1]
        np.testing.assert_allclose(plant.data.subtree_com[root], biped.com(q), atol=1e-12)


def test_no_self_contact_and_only_the_feet_on_the_floor(biped):
    airborne = MujocoPlant(biped, floor=False)  # every geometry collides with every other
    for q in (biped.q0, _standing_straight(biped)):
        airborne.set_state(q, np.zeros(biped.nv))
        assert airborne.data.ncon == 0
    on_floor = MujocoPlant(biped, contacts="model")  # the URDF's own collision shapes
    q = biped.q0.copy()
    q[2] -= 1e-4  # the soles 0.1 mm into the floor: touching at z = 0 is not yet a contact
    on_floor.set_state(q, np.zeros(biped.nv))
    model, data = on_floor.model, on_floor.data
    touching = {
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g])
        for contact in (data.contact[i] for i in range(data.ncon))
        for g in (contact.geom1, contact.geom2)
        if model.geom_bodyid[g] != 0
    }
    assert touching == {"left_foot", "right_foot"} and data.ncon == 8  # four corners per foot


@pytest.mark.slow
@pytest.mark.parametrize("contacts", ["soles", "model"])
def test_stands_for_three_seconds_under_joint_pd(biped, contacts):
    assert biped.control[:2] == (K_P, K_D)
    plant = MujocoPlant(biped, contacts=contacts)
    frames = ("pelvis", "left_sole", "right_sole")
    log = simulate(
        plant, JointPD(biped, K_P=K_P, K_D=K_D), None, q_t=biped.joints(biped.q0), duration=3.0, frames=frames
    )
    assert len(log) == 750
    assert np.abs(log.frames["pelvis"][:, 2] - biped.q0[2]).max() < 0.02
    for sole in frames[1:]:
        xy = log.frames[sole][:, :2]
        assert np.linalg.norm(xy - xy[0], axis=1).max() < 1e-3
    q, v = plant.state()
    rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    assert math.acos(min(1.0, rotation[2, 2])) < 0.02  # rad: the pelvis stays upright
    assert np.abs(biped.joints(q) - biped.joints(biped.q0)).max() < 0.01  # rad
    assert np.abs(v).max() < 0.01  # at rest, no chatter


def test_pd_holds_limbs_in_the_air_without_chatter(biped):
    """Off the ground the light feet and forearms must settle too (the swing leg of a gait)."""
    plant = MujocoPlant(biped, floor=False)
    q_t = biped.joints(biped.q0)
    q_t[[JOINTS.index(j) for j in ("left_ankle_pitch", "left_ankle_roll", "left_elbow")]] += 0.3
    simulate(plant, JointPD(biped, K_P=K_P, K_D=K_D), None, q_t=q_t, duration=0.5)
    q, v = plant.state()
    assert np.abs(biped.joints(q) - q_t).max() < 1e-3
    assert np.abs(v[6:]).max() < 0.05  # joint velocities; the base is in free fall
