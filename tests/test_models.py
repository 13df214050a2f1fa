from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc
from jacomp.models import example_robot_data_dir, load_urdf_string, resolve_package_uris


def test_scara4_layout(scara):
    assert scara.joint_names == ("stance_ankle", "stance_hip", "swing_hip", "swing_ankle")
    assert not scara.floating_base and scara.nq == scara.nv == scara.n_joints == 4
    # q0 of the README: stance leg up, pelvis across, swing leg down, foot out
    np.testing.assert_allclose(scara.frame_placement(scara.q0, "hip").translation, [0.5, 1, 0], atol=1e-12)
    np.testing.assert_allclose(scara.frame_placement(scara.q0, "foot").translation, [2, 0, 0], atol=1e-12)
    masses = [inertia.mass for inertia in scara.model.inertias[1:]]
    np.testing.assert_allclose(masses, [1.0] * 4)
    lengths = [np.linalg.norm(scara.model.jointPlacements[j].translation) for j in (2, 3, 4)]
    np.testing.assert_allclose(lengths, [1.0] * 3)


def test_scara4_vertical_mount_puts_gravity_in_the_plane():
    robot = jc.load_robot("scara4", mount="vertical")
    np.testing.assert_allclose(robot.frame_placement(robot.q0, "hip").translation, [0.5, 0, 1], atol=1e-12)
    np.testing.assert_allclose(robot.frame_placement(robot.q0, "foot").translation, [2, 0, 0], atol=1e-12)
    import pinocchio as pin

    gravity = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), robot.q0)
    assert abs(gravity[0]) > 1.0  # gravity loads the stance ankle
    horizontal = jc.load_robot("scara4")
    g0 = pin.computeGeneralizedGravity(horizontal.model, horizontal.model.createData(), horizontal.q0)
    np.testing.assert_allclose(g0, 0.0, atol=1e-12)


def test_unknown_mount_lists_the_mounts():
    with pytest.raises(jc.RobotModelError, match="horizontal, vertical"):
        jc.load_robot("scara4", mount="diagonal")


def test_talos_floating_base(talos):
    assert talos.floating_base and talos.nq == 39 and talos.nv == 38 and talos.n_joints == 32
    assert talos.frame("left_sole") == "left_sole_link"
    # half_sitting from the SRDF: feet flat on the ground
    sole = talos.frame_placement(talos.q0, "left_sole_link").translation
    assert abs(sole[2]) < 1e-3


def test_load_any_urdf_fixed_and_floating():
    urdf = example_robot_data_dir() / "g1_description" / "urdf" / "g1_29dof_rev_1_0.urdf"
    fixed = jc.load_urdf(urdf)
    floating = jc.load_urdf(urdf, floating_base=True)
    assert floating.nv == fixed.nv + 6 and floating.n_joints == fixed.n_joints == 29
    assert "package://" not in floating.urdf_xml  # meshes resolved to absolute paths
    mesh = next(line for line in floating.urdf_xml.splitlines() if "filename=" in line)
    assert Path(mesh.split('filename="')[1].split('"')[0]).is_file()


def test_resolve_package_uris_from_package_dirs(tmp_path):
    (tmp_path / "mypkg" / "meshes").mkdir(parents=True)
    (tmp_path / "mypkg" / "meshes" / "a.stl").write_text("solid")
    xml = '<mesh filename="package://mypkg/meshes/a.stl"/><mesh filename="package://other/b.stl"/>'
    out = resolve_package_uris(xml, package_dirs=[tmp_path])
    assert str(tmp_path / "mypkg" / "meshes" / "a.stl") in out
    assert "package://other/b.stl" in out  # unresolvable URIs are left for the caller to report


def test_missing_urdf(tmp_path):
    with pytest.raises(jc.RobotModelError, match="not found"):
        jc.load_urdf(tmp_path / "nope.urdf")


@pytest.mark.parametrize(
    "text, message",
    [("<robot name='r'><link name='a'>", "malformed"), ("<sdf/>", "not a URDF")],
)
def test_malformed_urdf(tmp_path, text, message):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(jc.RobotModelError, match=message):
        jc.load_urdf(path)


def test_continuous_joints_are_rejected_with_advice():
    xml = """<robot name="c"><link name="a"/><link name="b"><inertial><mass value="1"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"""
    with pytest.raises(jc.RobotModelError, match="revolute"):
        load_urdf_string(xml)


def test_unknown_robot_lists_builtins():
    with pytest.raises(jc.RobotModelError, match="scara4"):
        jc.load_robot("asimo")
    assert {"scara4", "talos"} <= set(jc.builtin_robots())


def test_unknown_frame_lists_frames(scara):
    with pytest.raises(jc.FrameNotFound) as info:
        scara.frame_id("knee")
    assert "hip" in str(info.value) and "foot" in str(info.value)
    assert info.value.name == "knee" and "stance_leg" in info.value.frames


def test_configuration_round_trip(talos):
    q = talos.configuration(talos.joints(talos.q0) + 0.1)
    np.testing.assert_allclose(talos.joints(q), talos.joints(talos.q0) + 0.1)
    np.testing.assert_allclose(q[:7], talos.q0[:7])
    with pytest.raises(jc.ShapeMismatch, match="expected 32"):
        talos.configuration(np.zeros(31))


def _inertial(mass: str, ixx: str = "0.1", iyy: str = "0.1", izz: str = "0.1") -> str:
    inertia = f'<inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>'
    return f'<inertial><mass value="{mass}"/>{inertia}</inertial>'


UNIT = _inertial("1")


def _two_links(inertial: str, joint_name: str = "j", link_name: str = "b") -> str:
    return f"""<robot name="r">
  <link name="a">{UNIT}</link>
  <link name="{link_name}">{inertial}</link>
  <joint name="{joint_name}" type="revolute"><parent link="a"/><child link="{link_name}"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


@pytest.mark.parametrize(
    ("inertial", "message"),
    [
        ('<inertial><mass value="heavy"/></inertial>', "value='heavy' is not a number"),
        ('<inertial><mass value="nan"/></inertial>', "is not finite"),
        ('<inertial><mass value="-1"/></inertial>', "negative mass"),
        (_inertial("1", ixx="-1"), "negative principal moment"),
        (_inertial("0", "1", "1", "1"), "no mass but an inertia"),
    ],
)
def test_impossible_physics_is_refused(inertial, message):
    with pytest.raises(jc.RobotModelError, match=message):
        load_urdf_string(_two_links(inertial))


def test_doubtful_inertia_warns_and_massless_frames_are_allowed():
    triangle = _inertial("1", "0.01", "0.01", "1")
    with pytest.warns(jc.models.robot.ModelWarning, match="triangle inequality"):
        load_urdf_string(_two_links(triangle))
    load_urdf_string(
        _two_links(
            '<inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>'
        )
    )


def test_duplicate_names_and_a_name_shared_by_a_link_and_a_joint():
    text = _two_links("").replace('<link name="b"></link>', '<link name="b"></link><link name="b"></link>')
    with pytest.raises(jc.RobotModelError, match="link names used twice: b"):
        load_urdf_string(text)
    robot = load_urdf_string(_two_links(UNIT, joint_name="b"))
    with pytest.raises(jc.RobotModelError, match=r"'b' is shared by 2 frames: 'b' \(joint\), 'b' \(body\)"):
        jc.FrameTask(robot, "b")


@pytest.mark.parametrize(
    ("joint", "message"),
    [
        ('<axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>', "zero axis"),
        ('<axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/>', "lower 1 > upper -1"),
    ],
)
def test_impossible_joints_are_refused(joint, message):
    text = _two_links(UNIT).replace(
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>', joint
    )
    with pytest.raises(jc.RobotModelError, match=message):
        load_urdf_string(text)


def test_a_mass_beyond_any_robot_and_a_loop_are_refused():
    with pytest.raises(jc.RobotModelError, match=r"mass of 1e\+300 kg"):
        load_urdf_string(_two_links(_inertial("1e300")))
    loop = _two_links(UNIT).replace(
        "</robot>",
        '<joint name="back" type="fixed"><parent link="b"/><child link="a"/></joint></robot>',
    )
    with pytest.raises(jc.RobotModelError, match="loop"):
        load_urdf_string(loop)


def test_urdfdoms_own_reason_is_in_the_message(capfd):
    text = _two_links(UNIT).replace('<child link="b"/>', '<child link="nowhere"/>')
    with pytest.raises(jc.RobotModelError, match="nowhere"):
        load_urdf_string(text)
    assert "nowhere" not in capfd.readouterr().err  # said once, in the message


def _description(tmp_path, extra: str, *, posture: str = "") -> Path:
    from jacomp.models.description import _data_dir

    urdf = _data_dir() / "scara4.urdf"
    path = tmp_path / "robot.toml"
    path.write_text(f'name = "s"\nurdf = "{urdf}"\n{extra}\n{posture}')
    return path


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("floating_base = 'no'", "floating_base must be true or false"),
        ("frames = 3", "frames must be a table"),
        ("extra_frames = 3", "extra_frames must be a table"),
        ("[control]\nK_P = true\nK_D = 1.0", r"\[control\] needs K_P"),
        ("[mounts]\nvertical = [1.0, 'a', 0.0]", "a mount is"),
    ],
)
def test_description_values_are_typed(tmp_path, extra, message):
    with pytest.raises(jc.RobotModelError, match=message):
        jc.load_robot(_description(tmp_path, extra), mount="vertical" if "mounts" in extra else None)


@pytest.mark.parametrize(("angle", "message"), [("'up'", "finite angle"), ("100.0", "beyond its limit")])
def test_posture_angles_are_numbers_within_the_limits(tmp_path, angle, message):
    path = _description(tmp_path, "", posture=f"[posture.joints]\nstance_hip = {angle}")
    with pytest.raises(jc.RobotModelError, match=message):
        jc.load_robot(path)


def test_a_malformed_srdf_and_a_binary_description_name_their_file(tmp_path):
    srdf = tmp_path / "junk.srdf"
    srdf.write_text("<robot")
    with pytest.raises(jc.RobotModelError, match=r"junk\.srdf"):
        jc.load_robot(_description(tmp_path, "", posture=f'[posture]\nsrdf = "{srdf}"\nname = "x"'))
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\x80\x81\x82")
    with pytest.raises(jc.RobotModelError, match=r"binary\.toml"):
        jc.load_robot(binary)


def test_rotation_xyzw_is_pinocchios_base_rotation_normalised():
    """Pinocchio's (x, y, z, w) order, as in q[3:7]; a quaternion off unit norm is normalised."""
    from jacomp.models.robot import rotation_xyzw

    rng = np.random.default_rng(3)
    for _ in range(5):
        quaternion = rng.normal(size=4)
        quaternion /= np.linalg.norm(quaternion)
        expected = pin.XYZQUATToSE3(np.r_[0.0, 0.0, 0.0, quaternion]).rotation
        assert np.allclose(rotation_xyzw(quaternion), expected, atol=1e-14)
        assert np.allclose(rotation_xyzw(1.5 * quaternion), expected, atol=1e-14)
