"""The MuJoCo plant: the robot simulated from the same URDF as the controller's model."""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from typing import Literal, NamedTuple, get_args

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_gain, as_vector, positive
from ..errors import FrameNotFound, InvalidParameter, RobotModelError
from ..models.robot import FLOATING_BASE_NQ, Robot, rotation_xyzw
from .disturbances import ModelErrors, Push

__all__ = ["Actuation", "GroundContact", "MujocoPlant"]

Actuation = Literal["torque", "position"]
"""How the joints are driven. ``"torque"``: motors whose torque the host computes at every
physics step (the explicit PD of Fig. 5, `jacomp.sim.JointPD`, semi-implicit Euler).
``"position"``: the robot's own joint servos, τ = K_P (q_d - q) + K_D (q̇_d - q̇) inside MuJoCo
(position actuators, the damping integrated implicitly), the way a humanoid's joint
controllers run; torques are clipped to the URDF effort limits."""

IMU_SITE = "imu"
"""Site of the simulated IMU, at the base frame's origin with its axes."""

SOLE_THICKNESS = 0.01
"""Height of the box added as each sole's contact geometry (``contacts="soles"``), m."""


class GroundContact(NamedTuple):
    """Contact with the floor now: centre of pressure, total force and the soles that touch."""

    cop: NDArray[np.float64]
    """Centre of pressure on the ground (2,), m; NaN without contact. On flat ground it is the ZMP."""
    force: float
    """Total normal force, N."""
    soles: frozenset[str]
    """Roles (``left_sole``, ``right_sole``) of the soles in contact."""


_SOLE_COLLISION = {"left_sole": (1, 2), "right_sole": (3, 0)}
"""(contype, conaffinity) of the sole boxes; the floor is (0, 1). MuJoCo collides two geoms when
one's contype shares a bit with the other's conaffinity."""

DEFAULT_TIMESTEP = 0.001
"""Physics (and PD) period in seconds: 1 kHz, four PD steps per 4 ms compensator sample."""


def _mujoco_spec(urdf_xml: str) -> mujoco.MjSpec:
    """Parse URDF text with MuJoCo, keeping absolute mesh paths."""
    try:
        spec = mujoco.MjSpec.from_string(urdf_xml)
    except ValueError as exc:
        raise RobotModelError(f"MuJoCo cannot read the URDF: {' '.join(str(exc).split())}") from None
    spec.strippath = False
    # MuJoCo's URDF import keeps collision geometry only; keep the geoms that are made
    # non-colliding (contacts="soles") so that they still render.
    spec.compiler.discardvisual = False
    unresolved = sorted(set(re.findall(r"package://[^\"'\s<>]+", urdf_xml)))
    if unresolved and any(m.file.startswith("package://") for m in spec.meshes):
        raise RobotModelError(
            "the URDF has mesh URIs that could not be resolved: "
            + ", ".join(unresolved[:5])
            + (" ..." if len(unresolved) > 5 else "")
            + "; pass package_dirs to load_urdf"
        )
    return spec


class MujocoPlant:
    """A MuJoCo simulation of ``robot`` with a torque actuator (motor) on every joint.

    The plant may differ from the controller's model by ``errors`` (`jacomp.sim.ModelErrors`:
    masses, payload, slope, friction, encoder offsets, servo gains, pushes), the modelling
    errors Jacobi Compensation exists for; the description's drive armature is added to the
    joints (the controller's model has none). ``actuation`` (see `Actuation`) defaults to the
    robot's own position servos for a floating base, with the description's ``[control]`` gains,
    and to host-computed torques for a fixed base. A floating-base robot gets a free joint; ``floor`` adds a
    ground plane with which only the robot's geometry collides. With ``contacts="soles"`` (the
    default for a robot with a sole size and a floor) only a box under each sole frame touches
    the floor: real robots' overlapping collision meshes would otherwise collide at t = 0.
    Every frame in ``sites`` (and
    each frame role of the robot's description) becomes a MuJoCo site, because MuJoCo merges
    the links attached by fixed joints.

    State is exchanged in Pinocchio's layout: q (nq,) with the base quaternion (x, y, z, w)
    and v (nv,) with the base twist in the base frame; torques are joint-space (n,).
    """

    def __init__(
        self,
        robot: Robot,
        *,
        timestep: float = DEFAULT_TIMESTEP,
        errors: ModelErrors | None = None,
        floor: bool | None = None,
        contacts: Literal["model", "soles"] | None = None,
        sites: Iterable[str] = (),
        actuation: Actuation | None = None,
    ) -> None:
        self.robot = robot
        errors = ModelErrors() if errors is None else errors
        if not isinstance(errors, ModelErrors):
            raise InvalidParameter(f"errors must be a jacomp.sim.ModelErrors, got {errors!r}")
        actuation = ("position" if robot.floating_base else "torque") if actuation is None else actuation
        if actuation not in get_args(Actuation):
            raise InvalidParameter(
                f"actuation must be one of {', '.join(get_args(Actuation))}, got {actuation!r}"
            )
        self.errors, self.actuation = errors, actuation
        n = robot.n_joints
        self.encoder_offset = errors.joint_values("encoder_offset", n)
        self._gain_scale = errors.joint_values("servo_gain_scale", n)
        spec = _mujoco_spec(robot.urdf_xml)
        spec.option.timestep = positive(timestep, "timestep")
        spec.option.gravity = np.array(robot.model.gravity.linear)
        if actuation == "position":  # the servos' damping is integrated implicitly, as in a real drive
            spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        self._scale_masses(spec, errors.mass_scale)
        self._offset_coms(spec, errors.com_offset)
        if errors.payload is not None:
            payload = errors.payload
            body = self._body(spec, payload.body)
            load = body.add_body(name="payload", pos=list(payload.offset))
            load.mass = payload.mass
            load.inertia = [1e-6, 1e-6, 1e-6]  # a point mass (MuJoCo needs a positive inertia)
            load.explicitinertial = True
        root = spec.worldbody.first_body()
        if robot.floating_base:
            root.add_freejoint(name="root_joint")
        self.has_floor = robot.floating_base if floor is None else floor
        if contacts is None:
            contacts = "soles" if self.has_floor and robot.sole_size is not None else "model"
        if contacts not in ("model", "soles"):
            raise RobotModelError(f"contacts must be 'model' or 'soles', got {contacts!r}")
        self.contacts = contacts
        self._sole_roles = [role for role in ("left_sole", "right_sole") if role in robot.frames]
        if self.has_floor:
            self._add_floor(spec)
        armature = robot.control.armature if robot.control else 0.0
        effort = robot.model.effortLimit[robot.idx_v]
        for j, joint in enumerate(robot.joint_names):
            if armature:
                spec.joint(joint).armature = armature
            actuator = spec.add_actuator(name=joint, target=joint)
            actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
            actuator.set_to_motor()
            if actuation == "position" and errors.effort_scale is not None and effort[j] > 0:
                actuator.forcelimited = True
                actuator.forcerange = [-effort[j] * errors.effort_scale, effort[j] * errors.effort_scale]
        self.site_names = tuple(dict.fromkeys([*robot.frames.values(), *sites]))
        self._add_sites(spec, self.site_names)
        self._add_sensors(spec)
        try:
            self.model = spec.compile()
        except ValueError as exc:
            raise RobotModelError(
                f"MuJoCo cannot compile {robot.name}: {' '.join(str(exc).split())}"
            ) from None
        self.spec = spec
        self.data = mujoco.MjData(self.model)
        self._index_state()
        self._pushes = tuple((push, self._push_body(push)) for push in errors.pushes)
        self._ctrl = np.zeros(n)
        self._K_P, self._K_D = np.zeros(n), np.zeros(n)
        if actuation == "position":
            if robot.control is not None:
                self.set_servo_gains(robot.control.K_P, robot.control.K_D)
        self.set_state(robot.q0, np.zeros(robot.nv))

    # -- construction -------------------------------------------------------------------
    def _body(self, spec: mujoco.MjSpec, name: str) -> mujoco.MjsBody:
        """A MuJoCo body by name, or by frame role (``base``, ``torso``) or Pinocchio frame."""
        bodies = {b.name: b for b in spec.bodies if b.name != "world"}
        if name in bodies:
            return bodies[name]
        frame = self.robot.frames.get(name, name)
        if self.robot.model.existFrame(frame):
            return self._body_and_placement(spec, frame)[0]
        raise FrameNotFound(
            name, [*self.robot.frames, *bodies], robot=f"the roles and MuJoCo bodies of {self.robot.name}"
        )

    def _offset_coms(self, spec: mujoco.MjSpec, offsets: Mapping[str, tuple[float, float, float]]) -> None:
        for name, offset in offsets.items():
            body = self._body(spec, name)
            body.ipos = np.asarray(body.ipos) + np.asarray(offset, dtype=float)

    def _scale_masses(self, spec: mujoco.MjSpec, mass_scale: float | Mapping[str, float]) -> None:
        bodies = {b.name: b for b in spec.bodies if b.name != "world"}
        scales = (
            dict.fromkeys(bodies, float(mass_scale))
            if isinstance(mass_scale, (int, float))
            else {self._body(spec, name).name: scale for name, scale in mass_scale.items()}
        )
        for name, scale in scales.items():
            positive(scale, f"mass_scale[{name!r}]")
            bodies[name].mass *= scale
            bodies[name].inertia = np.asarray(bodies[name].inertia) * scale
            bodies[name].fullinertia = np.asarray(bodies[name].fullinertia) * scale

    def _add_floor(self, spec: mujoco.MjSpec) -> None:
        soles_only, sole_size = self.contacts == "soles", self.robot.sole_size
        if soles_only and sole_size is None:
            raise RobotModelError(
                f"{self.robot.name}: contacts='soles' needs a [soles] size in its description"
            )
        for geom in spec.geoms:  # robot geometry collides with the floor only (or not at all)
            geom.contype, geom.conaffinity = (0, 0) if soles_only else (1, 0)
        if soles_only and sole_size is not None:
            length, width = (self.errors.sole_scale * s for s in sole_size)
            for role in self._sole_roles:
                body, placement = self._body_and_placement(spec, self.robot.frames[role])
                box = body.add_geom(name=f"{role}_contact", type=mujoco.mjtGeom.mjGEOM_BOX)
                box.size = [length / 2, width / 2, SOLE_THICKNESS / 2]
                box.pos = placement.act(np.array([0.0, 0.0, SOLE_THICKNESS / 2]))
                box.quat = _wxyz(placement.rotation)
                # both touch the floor (conaffinity 1) and each other (bit 2): a swing foot can
                # strike the stance foot
                box.contype, box.conaffinity = _SOLE_COLLISION[role]
                box.friction = [self.errors.friction, 0.005, 0.0001]  # MuJoCo takes the larger of the pair
        spec.add_texture(
            name="grid",
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
            rgb1=[0.32, 0.36, 0.42],
            rgb2=[0.22, 0.25, 0.3],
            width=256,
            height=256,
        )
        material = spec.add_material(name="grid", texrepeat=[8.0, 8.0], reflectance=0.05)
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
        floor = spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, material="grid")
        floor.size = [0.0, 0.0, 0.05]
        floor.contype, floor.conaffinity = 0, 1
        floor.friction = [self.errors.friction, 0.005, 0.0001]
        floor.quat = _wxyz(self.floor_rotation)
        spec.worldbody.add_light(pos=[0.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0], castshadow=False)

    def _body_and_placement(self, spec: mujoco.MjSpec, frame_name: str) -> tuple[mujoco.MjsBody, pin.SE3]:
        """The MuJoCo body that carries a Pinocchio frame, and the frame's placement in it."""
        model = self.robot.model
        frame = model.frames[self.robot.frame_id(frame_name)]
        parent = frame.parentJoint
        if parent == 0:
            return spec.worldbody, frame.placement
        if self.robot.floating_base and parent == 1:
            return spec.worldbody.first_body(), frame.placement
        body = next(b for b in spec.bodies for j in b.joints if j.name == model.names[parent])
        return body, frame.placement

    def _add_sites(self, spec: mujoco.MjSpec, frames: Iterable[str]) -> None:
        for name in frames:
            body, placement = self._body_and_placement(spec, name)
            body.add_site(name=name, pos=placement.translation, quat=_wxyz(placement.rotation))

    def _add_sensors(self, spec: mujoco.MjSpec) -> None:
        """An IMU on the base and a 6-axis force/torque sensor at each sole (floating base only).

        The F/T sites sit at the sole frames, inside the foot bodies: they measure the wrench
        between the foot and the leg (MuJoCo's force and torque sensors), about the sole centre.
        """
        if not self.robot.floating_base:
            return
        root = spec.worldbody.first_body()
        root.add_site(name=IMU_SITE)
        site = mujoco.mjtObj.mjOBJ_SITE
        for kind, suffix in (
            (mujoco.mjtSensor.mjSENS_FRAMEQUAT, "quat"),
            (mujoco.mjtSensor.mjSENS_GYRO, "gyro"),
            (mujoco.mjtSensor.mjSENS_ACCELEROMETER, "accelerometer"),
        ):
            spec.add_sensor(name=f"{IMU_SITE}_{suffix}", type=kind, objtype=site, objname=IMU_SITE)
        for role in self._sole_roles:
            body, placement = self._body_and_placement(spec, self.robot.frames[role])
            body.add_site(name=f"{role}_ft", pos=placement.translation, quat=_wxyz(placement.rotation))
            for kind, suffix in (
                (mujoco.mjtSensor.mjSENS_FORCE, "force"),
                (mujoco.mjtSensor.mjSENS_TORQUE, "torque"),
            ):
                spec.add_sensor(name=f"{role}_{suffix}", type=kind, objtype=site, objname=f"{role}_ft")

    def _push_body(self, push: Push) -> int:
        name = self._body(self.spec, push.body).name
        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)

    def sensor(self, name: str) -> NDArray[np.float64]:
        """The current reading of a MuJoCo sensor by name (a view into ``data.sensordata``)."""
        sensor_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SENSOR, name)
        if sensor_id < 0:
            names = [self.model.sensor(i).name for i in range(self.model.nsensor)]
            raise FrameNotFound(name, names, robot="the plant's sensors")
        start, dim = self.model.sensor_adr[sensor_id], self.model.sensor_dim[sensor_id]
        return self.data.sensordata[start : start + dim]

    def _index_state(self) -> None:
        model, robot = self.model, self.robot
        jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot.joint_names]
        self._qpos_j = np.array([model.jnt_qposadr[j] for j in jids], dtype=np.intp)
        self._qvel_j = np.array([model.jnt_dofadr[j] for j in jids], dtype=np.intp)
        self._act = np.array(
            [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in robot.joint_names],
            dtype=np.intp,
        )
        self._site_ids = {n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, n) for n in self.site_names}
        self._floor_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self._root = int(model.body_rootid[1])
        self._sole_boxes = {
            i
            for role in self._sole_roles
            if (i := mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{role}_contact")) >= 0
        }
        self._sole_body = {
            int(model.site_bodyid[self._site_ids[robot.frames[role]]]): role for role in self._sole_roles
        }

    # -- state --------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time since the last reset, s."""
        return float(self.data.time)

    @property
    def timestep(self) -> float:
        """MuJoCo's physics timestep, s."""
        return float(self.model.opt.timestep)

    def set_state(self, q: ArrayLike, v: ArrayLike) -> None:
        """Set q (nq,) and v (nv,) in Pinocchio's layout; time is reset to 0."""
        q = as_vector(q, self.robot.nq, "q")
        v = as_vector(v, self.robot.nv, "v")
        data = self.data
        mujoco.mj_resetData(self.model, data)
        robot = self.robot
        if robot.floating_base:
            data.qpos[:3] = q[:3]
            data.qpos[3:7] = [q[6], q[3], q[4], q[5]]
            # MuJoCo: world linear, local angular
            data.qvel[:3] = rotation_xyzw(q[3:FLOATING_BASE_NQ]) @ v[:3]
            data.qvel[3:6] = v[3:6]
        data.qpos[self._qpos_j] = q[robot.idx_q]
        data.qvel[self._qvel_j] = v[robot.idx_v]
        mujoco.mj_forward(self.model, data)

    def state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The true state (q, v) in Pinocchio's layout (copies): the simulator's, without the
        encoders' offsets (`joint_state` and `jacomp.sim.sensors` give what is measured)."""
        robot, data = self.robot, self.data
        q = np.empty(robot.nq)
        v = np.empty(robot.nv)
        if robot.floating_base:
            w, x, y, z = data.qpos[3:7]
            q[:3] = data.qpos[:3]
            q[3:FLOATING_BASE_NQ] = [x, y, z, w]
            v[:3] = rotation_xyzw(q[3:FLOATING_BASE_NQ]).T @ data.qvel[:3]
            v[3:6] = data.qvel[3:6]
        q[robot.idx_q] = data.qpos[self._qpos_j]
        v[robot.idx_v] = data.qvel[self._qvel_j]
        return q, v

    def joint_state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """What the joint encoders read (n,) each, in ``robot.joint_names`` order: positions
        (with the plant's ``encoder_offset``) and velocities."""
        return self.data.qpos[self._qpos_j] + self.encoder_offset, self.data.qvel[self._qvel_j]

    @property
    def floor_rotation(self) -> NDArray[np.float64]:
        """Rotation (3, 3) of the floor plane (identity unless the errors give a slope)."""
        slope = self.errors.slope
        return np.eye(3) if slope is None else slope.rotation

    def place(self, q: ArrayLike) -> None:
        """Start at rest in configuration q (nq,) as planned on flat ground, carried onto the
        floor: on a slope the whole robot is rotated with the floor about the world origin."""
        q = as_vector(q, self.robot.nq, "q").copy()
        if self.robot.floating_base and self.errors.slope is not None:
            base = pin.SE3(self.floor_rotation, np.zeros(3)) * pin.XYZQUATToSE3(q[:FLOATING_BASE_NQ])
            q[:FLOATING_BASE_NQ] = pin.SE3ToXYZQUAT(base)
        self.set_state(q, np.zeros(self.robot.nv))

    @property
    def servo_gains(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The servos' realised K_P, K_D (n,) each (nominal gains times ``servo_gain_scale``)."""
        return self._K_P.copy(), self._K_D.copy()

    def set_servo_gains(self, K_P: ArrayLike, K_D: ArrayLike) -> None:
        """Set the joint servos' nominal gains (``actuation="position"``), scalars or (n,)."""
        if self.actuation != "position":
            raise InvalidParameter("servo gains are for actuation='position'; this plant takes torques")
        n = self.robot.n_joints
        K_P = as_gain(K_P, n, "K_P") * self._gain_scale
        K_D = as_gain(K_D, n, "K_D") * self._gain_scale
        model, act = self.model, self._act
        model.actuator_gaintype[act] = mujoco.mjtGain.mjGAIN_FIXED
        model.actuator_biastype[act] = mujoco.mjtBias.mjBIAS_AFFINE
        model.actuator_gainprm[act, 0] = K_P
        model.actuator_biasprm[act, 0] = 0.0
        model.actuator_biasprm[act, 1] = -K_P
        model.actuator_biasprm[act, 2] = -K_D
        self._K_P, self._K_D = K_P, K_D

    def command(self, q_d: NDArray[np.float64], v_d: NDArray[np.float64]) -> None:
        """Send q_d, q̇_d (n,) to the position servos; they hold them until the next command.

        The servo acts on the encoder reading: with an encoder offset it holds the joint that
        far from q_d. The velocity feed-forward enters the set point, K_P (q_d + q̇_d K_D/K_P - q)
        - K_D q̇ = K_P (q_d - q) + K_D (q̇_d - q̇).
        """
        if self.actuation != "position":
            raise InvalidParameter("command() is for actuation='position'; this plant takes torques (step)")
        if not self._K_P.any():
            raise InvalidParameter(
                f"{self.robot.name}: the position servos have no gains; call set_servo_gains"
            )
        np.subtract(q_d, self.encoder_offset, out=self._ctrl)
        self._ctrl += v_d * self._K_D / self._K_P
        self.data.ctrl[self._act] = self._ctrl

    def restart_clock(self, at: float = 0.0) -> None:
        """Set the simulated time to ``at`` s, the state kept: a walk that starts after the robot
        settled runs its settling from -settle (no push is due before 0) and starts at 0."""
        self.data.time = float(at)

    def advance(self, steps: int) -> None:
        """Run ``steps`` physics steps of `timestep` s with the current commands (and any push due)."""
        if not self._pushes:
            mujoco.mj_step(self.model, self.data, nstep=steps)
            return
        for _ in range(steps):  # a push starts and ends on physics steps, not on control samples
            self._apply_pushes()
            mujoco.mj_step(self.model, self.data)

    def step(self, tau: ArrayLike) -> None:
        """Apply joint torques tau (n,) in N m for one physics step (``actuation="torque"``)."""
        if self.actuation != "torque":
            raise InvalidParameter("step(tau) is for actuation='torque'; this plant's servos take command()")
        self.data.ctrl[self._act] = tau
        self._apply_pushes()
        mujoco.mj_step(self.model, self.data)

    def _apply_pushes(self) -> None:
        if not self._pushes:
            return
        now = self.data.time
        self.data.xfrc_applied[:] = 0.0
        for push, body in self._pushes:
            if push.time <= now < push.time + push.duration:
                self.data.xfrc_applied[body, :3] += push.force

    def ground_contact(self) -> GroundContact:
        """Centre of pressure (m, world) and normal force (N) of the floor contacts, and the soles that
        touch the floor."""
        model, data, floor = self.model, self.data, self._floor_id
        contacts = data.contact  # arrays over the ncon contacts
        geom1, geom2 = contacts.geom1, contacts.geom2
        on_floor = np.flatnonzero((geom1 == floor) | (geom2 == floor))
        force = np.zeros(6)
        normal = np.empty(len(on_floor))
        for j, i in enumerate(on_floor.tolist()):
            mujoco.mj_contactForce(model, data, i, force)
            normal[j] = force[0]
        normal = np.abs(normal * contacts.frame[on_floor, 2])  # the normal force's vertical part
        total = float(normal.sum())
        if total <= 0:
            return GroundContact(np.full(2, np.nan), total, frozenset())
        others = np.where(geom1[on_floor] == floor, geom2[on_floor], geom1[on_floor])
        bodies = model.geom_bodyid[others[normal > 0]]  # a sole touching with no force bears nothing
        soles = frozenset(role for b in bodies.tolist() if (role := self._sole_body.get(b)) is not None)
        return GroundContact(normal @ contacts.pos[on_floor, :2] / total, total, soles)

    def feet_touch(self) -> bool:
        """Whether the two sole boxes are in contact with each other (a foot strikes the other)."""
        if len(self._sole_boxes) < 2:
            return False
        a, b = self._sole_boxes
        geom1, geom2 = self.data.contact.geom1, self.data.contact.geom2
        return bool(np.any(((geom1 == a) & (geom2 == b)) | ((geom1 == b) & (geom2 == a))))

    def centre_of_mass(self) -> NDArray[np.float64]:
        """The plant's true centre of mass in the world (3,), m (its masses, not the model's)."""
        return self.data.subtree_com[self._root].copy()

    def site_placement(self, frame: str) -> pin.SE3:
        """World placement (``pin.SE3``, translation in m) of a frame that was added as a site."""
        site = self._site(frame)
        return pin.SE3(self.data.site_xmat[site].reshape(3, 3).copy(), self.data.site_xpos[site].copy())

    def _site(self, frame: str) -> int:
        try:
            return self._site_ids[frame]
        except KeyError:
            raise FrameNotFound(frame, self.site_names, robot="the plant's sites") from None

    def site_position(self, frame: str) -> NDArray[np.float64]:
        """World position (3,), m, of a frame that was added as a site."""
        return self.data.site_xpos[self._site(frame)].copy()


def _wxyz(rotation: NDArray[np.float64]) -> list[float]:
    quat = pin.Quaternion(rotation)
    return [quat.w, quat.x, quat.y, quat.z]
