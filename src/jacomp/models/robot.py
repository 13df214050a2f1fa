"""A robot model: the Pinocchio model built from a URDF, with its actuated-joint layout."""

from __future__ import annotations

import math
import os
import sys
import tempfile
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector
from ..errors import FrameNotFound, RobotModelError
from .packages import resolve_package_uris

__all__ = [
    "ControlDefaults",
    "ModelWarning",
    "Robot",
    "check_physics",
    "load_urdf",
    "load_urdf_string",
    "rotation_xyzw",
]

FLOATING_BASE_NQ, FLOATING_BASE_NV = 7, 6


def rotation_xyzw(quaternion: ArrayLike) -> NDArray[np.float64]:
    """The rotation (3, 3) of a quaternion in Pinocchio's order (x, y, z, w), normalised: a
    floating base's is ``q[3:7]``."""
    return pin.Quaternion(np.asarray(quaternion, dtype=float)).normalized().matrix()  # from (x, y, z, w)


class ControlDefaults(NamedTuple):
    """Joint-servo facts of a robot description (``[control]``), used by the simulation."""

    K_P: float
    """PD stiffness that holds the robot, N m/rad."""
    K_D: float
    """PD damping, N m s/rad."""
    armature: float = 0.0
    """Reflected rotor inertia of each joint's drive, kg m² (MuJoCo plant only: URDF has none)."""


@dataclass(frozen=True, eq=False)
class Robot:
    """A Pinocchio model with what jacomp needs around it.

    ``model`` follows Pinocchio's conventions (a free-flyer first for a floating base:
    q = [x y z qx qy qz qw, joints], v = [v_base (local), w_base (local), joints]).
    The *joint space* used for trajectories and commands is the actuated 1-DoF joints,
    ``joint_names``, at indices ``idx_q`` of q and ``idx_v`` of v.
    ``urdf_xml`` is the URDF text with ``package://`` URIs resolved; the MuJoCo plant is built
    from it so that controller and plant share one description. ``frames`` maps roles
    (``left_sole``, ``right_sole``, ``base``, ``torso``, and ``trunk`` where the gaits' whole-body
    IK holds another frame upright than the torso) to frame names; each sole frame sits at the
    centre of its sole's contact rectangle, z up, x forward.
    """

    name: str
    model: pin.Model
    urdf_xml: str
    floating_base: bool
    q0: NDArray[np.float64]
    frames: Mapping[str, str] = field(default_factory=dict)
    source: Path | None = None
    sole_size: tuple[float, float] | None = None
    """Length (along the sole frame's x) and width (y) of each foot sole rectangle, metres."""
    control: ControlDefaults | None = None
    walking: Mapping[str, float | str | bool | Mapping[str, float]] = field(default_factory=dict)
    """Walking-compensation defaults of the description (``[walking]``): the feedback law's name
    and gains, the step adjustment (a bool or a table of its fields, `jacomp.walking.stepping`),
    and the measured safe limits (see `jacomp.walking.safety`)."""
    joint_names: tuple[str, ...] = field(init=False)
    idx_q: NDArray[np.intp] = field(init=False)
    idx_v: NDArray[np.intp] = field(init=False)

    def __post_init__(self) -> None:
        model = self.model
        first = 2 if self.floating_base else 1
        names, idx_q, idx_v = [], [], []
        for jid in range(first, model.njoints):
            joint = model.joints[jid]
            if joint.nq != 1 or joint.nv != 1:
                raise RobotModelError(
                    f"{self.name}: joint {model.names[jid]!r} has nq={joint.nq}, nv={joint.nv}; "
                    "jacomp supports revolute and prismatic joints (use 'revolute' instead of "
                    "'continuous' in the URDF)"
                )
            names.append(model.names[jid])
            idx_q.append(joint.idx_q)
            idx_v.append(joint.idx_v)
        object.__setattr__(self, "joint_names", tuple(names))
        object.__setattr__(self, "idx_q", np.array(idx_q, dtype=np.intp))
        object.__setattr__(self, "idx_v", np.array(idx_v, dtype=np.intp))
        object.__setattr__(self, "q0", as_vector(self.q0, model.nq, f"{self.name} q0"))
        for frame in self.frames.values():
            self.frame_id(frame)  # a description naming a missing frame fails at load time

    @property
    def nq(self) -> int:
        """Size of a configuration q in Pinocchio's layout (base pose as xyz + quaternion first)."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of a velocity v in Pinocchio's layout (base twist first, 6 for a free-flyer)."""
        return self.model.nv

    @property
    def n_joints(self) -> int:
        """Number of actuated joints n (the paper's n)."""
        return len(self.joint_names)

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Names of the model's frames, each once, in Pinocchio's order."""
        return tuple(dict.fromkeys(f.name for f in self.model.frames))

    def frame_id(self, name: str) -> int:
        """Pinocchio index of frame ``name``; `FrameNotFound` lists the valid names, and a name
        that a link and a joint share (ANYmal's URDF) is a `RobotModelError` naming both."""
        if not isinstance(name, str) or not self.model.existFrame(name):
            raise FrameNotFound(str(name), self.frame_names, robot=self.name)
        matches = [frame for frame in self.model.frames if frame.name == name]
        if len(matches) > 1:
            kinds = ", ".join(f"{name!r} ({frame.type.name.lower()})" for frame in matches)
            raise RobotModelError(
                f"{self.robot_name_or_file}: the frame name {name!r} is shared by {len(matches)} frames: "
                f"{kinds}; rename the link or the joint in the URDF to use it"
            )
        return self.model.getFrameId(name)

    @property
    def robot_name_or_file(self) -> str:
        """The URDF path the robot was loaded from, or its name, for messages."""
        return str(self.source) if self.source is not None else self.name

    def frame(self, role: str) -> str:
        """The frame that plays ``role`` (e.g. ``"left_sole"``) in this robot's description."""
        try:
            return self.frames[role]
        except KeyError:
            raise FrameNotFound(role, self.frames, robot=f"{self.name}'s frame roles") from None

    def joints(self, q: ArrayLike) -> NDArray[np.float64]:
        """The joint-space part of a configuration q (nq,) -> (n,)."""
        return as_vector(q, self.nq, "q")[self.idx_q]

    def configuration(self, q_joints: ArrayLike, base: ArrayLike | None = None) -> NDArray[np.float64]:
        """A full configuration from joint angles (n,), plus the base pose (7,) for a floating base.

        Without ``base`` the base pose of ``q0`` is used.
        """
        q = self.q0.copy()
        q[self.idx_q] = as_vector(q_joints, self.n_joints, "q_joints")
        if base is not None:
            if not self.floating_base:
                raise RobotModelError(f"{self.name} has a fixed base; do not pass a base pose")
            q[:FLOATING_BASE_NQ] = as_vector(base, FLOATING_BASE_NQ, "base pose")
        return q

    def frame_placement(self, q: ArrayLike, frame: str) -> pin.SE3:
        """Placement (``pin.SE3``, translation in m) of ``frame`` in the world at configuration q
        (a convenience, not the hot path)."""
        fid = self.frame_id(frame)
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, as_vector(q, self.nq, "q"))
        return data.oMf[fid].copy()

    def mass_matrix(self, q: ArrayLike, data: pin.Data | None = None) -> NDArray[np.float64]:
        """The joint-space inertia matrix M(q) (nv, nv), symmetric (Pinocchio's CRBA)."""
        data = self.model.createData() if data is None else data
        upper = pin.crba(self.model, data, as_vector(q, self.nq, "q"))  # CRBA fills the upper triangle
        return np.triu(upper) + np.triu(upper, 1).T

    def com(self, q: ArrayLike) -> NDArray[np.float64]:
        """Centre of mass in the world at configuration q, metres."""
        data = self.model.createData()
        return pin.centerOfMass(self.model, data, as_vector(q, self.nq, "q")).copy()


class ModelWarning(UserWarning):
    """A URDF that loads but whose physics is doubtful (a massive link with a degenerate inertia)."""


INERTIA_TOLERANCE = 1e-9
"""Relative tolerance (of the inertia's trace) of the positive-definiteness and triangle checks."""


def check_physics(root: ET.Element, where: str) -> None:
    """Refuse a URDF whose numbers do not parse or are impossible; warn about doubtful inertias.

    Rules: link and joint names are unique; every ``<mass>`` and ``<inertia>`` attribute is a
    finite number; a mass is >= 0; a link of mass 0 is a massless frame (common for sensor
    frames) and its inertia must be 0 too; a link with mass has an inertia matrix with no
    negative eigenvalue (`RobotModelError`); a link moved by a joint (not fixed to another link,
    whose composite is what is simulated) has one that is positive definite and satisfies the
    triangle inequality I1 + I2 >= I3 of its principal moments (else `ModelWarning`: several
    example-robot-data models have such links, e.g. iCub's head).
    """
    for kind in ("link", "joint"):
        names = [str(element.get("name")) for element in root.findall(kind)]  # not the transmissions' joints
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise RobotModelError(f"{where}: {kind} names used twice: {', '.join(map(str, repeated))}")
    _check_tree(root, where)
    for joint in root.findall("joint"):
        _check_joint(joint, where)
    rigidly_attached = {
        child.get("link")
        for joint in root.findall("joint")
        if joint.get("type") == "fixed" and (child := joint.find("child")) is not None
    }
    doubtful = []
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        name = link.get("name")
        mass_element = inertial.find("mass")
        mass = (
            _number(mass_element, "value", f"{where}: link {name!r} <mass>")
            if mass_element is not None
            else 0.0
        )
        if mass < 0:
            raise RobotModelError(f"{where}: link {name!r} has a negative mass {mass}")
        if mass > MAX_LINK_MASS:
            raise RobotModelError(
                f"{where}: link {name!r} has a mass of {mass:g} kg, more than {MAX_LINK_MASS:g} kg: "
                f"a unit error? (URDF masses are in kg)"
            )
        element = inertial.find("inertia")
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        values = (
            [_number(element, k, f"{where}: link {name!r} <inertia>") for k in keys]
            if element is not None
            else [0.0] * 6
        )
        xx, xy, xz, yy, yz, zz = values
        moments = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
        scale = max(float(np.abs(moments).sum()), 1e-300)
        if mass == 0:
            if np.abs(moments).max() > 0:
                raise RobotModelError(f"{where}: link {name!r} has no mass but an inertia {values}")
            continue
        if moments[0] < -INERTIA_TOLERANCE * scale:
            raise RobotModelError(
                f"{where}: link {name!r}: its inertia has a negative principal moment {moments[0]:.3g} kg m²"
            )
        if name in rigidly_attached:  # only the composite with its parent body is simulated
            continue
        singular = moments[0] <= INERTIA_TOLERANCE * scale
        if singular or moments[0] + moments[1] < moments[2] * (1 - INERTIA_TOLERANCE):
            doubtful.append(str(name))
    if doubtful:
        warnings.warn(
            f"{where}: links with mass whose inertia is singular or breaks the triangle inequality "
            f"I1 + I2 >= I3: {', '.join(doubtful)}",
            ModelWarning,
            stacklevel=3,
        )


MAX_LINK_MASS = 1e5
"""Heaviest link taken, kg: a hundred tonnes is no humanoid's part; beyond it a URDF's mass is a
unit error or a typo (a mass of 1e300 kg makes every gain unstable instead of being refused)."""


def _check_tree(root: ET.Element, where: str) -> None:
    """One root link, every other link the child of exactly one joint, no loop."""
    parent_of: dict[str, tuple[str, str]] = {}  # child link -> (joint, parent link)
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            continue  # urdfdom names what is missing
        name, link = joint.get("name"), child.get("link")
        link = str(link)
        if link in parent_of:
            raise RobotModelError(
                f"{where}: link {link!r} is the child of two joints, {parent_of[link][0]!r} and {name!r}"
            )
        parent_of[link] = (str(name), str(parent.get("link")))
    for start in parent_of:
        seen, link = [start], start
        while link in parent_of:
            link = parent_of[link][1]
            if link == start:
                joints = " -> ".join(parent_of[x][0] for x in seen)
                raise RobotModelError(
                    f"{where}: the joints {joints} make a loop through link {start!r}; a URDF is a tree "
                    f"with one root link"
                )
            if link in seen:
                break
            seen.append(link)


def _check_joint(joint: ET.Element, where: str) -> None:
    """A moving joint's axis is a non-zero vector and its limit has lower <= upper."""
    name, kind = joint.get("name"), joint.get("type")
    if kind not in ("revolute", "continuous", "prismatic"):
        return
    axis = joint.find("axis")
    if axis is not None:
        text = axis.get("xyz", "1 0 0")
        try:
            values = [float(v) for v in text.split()]
        except ValueError:
            raise RobotModelError(f"{where}: joint {name!r} <axis xyz={text!r}> is not 3 numbers") from None
        if len(values) != 3 or not all(map(math.isfinite, values)):
            raise RobotModelError(f"{where}: joint {name!r} <axis xyz={text!r}> is not 3 finite numbers")
        if math.hypot(*values) < 1e-9:
            raise RobotModelError(f"{where}: joint {name!r} has a zero axis xyz={text!r}: it moves nothing")
    limit = joint.find("limit")
    if limit is not None and kind != "continuous":
        lower = _number(limit, "lower", f"{where}: joint {name!r} <limit>")
        upper = _number(limit, "upper", f"{where}: joint {name!r} <limit>")
        if lower > upper:
            raise RobotModelError(
                f"{where}: joint {name!r} has a <limit> with lower {lower:g} > upper {upper:g}"
            )


@contextmanager
def _c_stderr() -> Iterator[list[str]]:
    """Capture what C++ libraries (urdfdom) print on file descriptor 2 during the block; the
    lines are in the yielded list afterwards."""
    lines: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no file descriptor 2 (an embedded interpreter)
        yield lines
        return
    with tempfile.TemporaryFile() as capture:
        os.dup2(capture.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            capture.seek(0)
            lines.extend(capture.read().decode("utf-8", "replace").splitlines())


def _urdfdom_reason(lines: list[str]) -> str:
    """urdfdom's own reason from its stderr (its ``Error:`` lines, not the source locations)."""
    errors = [line.split("Error:", 1)[1].strip() for line in lines if "Error:" in line]
    return "; ".join(e for e in errors if e)


def _number(element: ET.Element, attribute: str, where: str) -> float:
    text = element.get(attribute, "0")
    try:
        value = float(text)
    except ValueError:
        raise RobotModelError(f"{where} {attribute}={text!r} is not a number") from None
    if not math.isfinite(value):
        raise RobotModelError(f"{where} {attribute}={text!r} is not finite")
    return value


def load_urdf_string(
    xml: str,
    *,
    floating_base: bool = False,
    name: str | None = None,
    q0: ArrayLike | None = None,
    frames: Mapping[str, str] | None = None,
    source: Path | None = None,
    package_dirs: Iterable[Path] = (),
) -> Robot:
    """Build a `Robot` from URDF text; see `load_urdf`."""
    urdf_dir = source.parent if source is not None else None
    xml = resolve_package_uris(xml, urdf_dir=urdf_dir, package_dirs=package_dirs)
    where = str(source) if source is not None else "URDF string"
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise RobotModelError(f"{where}: malformed URDF: {exc}") from None
    if root.tag != "robot":
        raise RobotModelError(f"{where}: not a URDF (root element <{root.tag}>, expected <robot>)")
    check_physics(root, where)
    try:
        with _c_stderr() as printed:
            if floating_base:
                model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
            else:
                model = pin.buildModelFromXML(xml)
    except (ValueError, RuntimeError) as exc:
        reason = _urdfdom_reason(printed)
        raise RobotModelError(
            f"{where}: not a valid URDF: {reason}"
            if reason
            else f"{where}: Pinocchio cannot build the model: {exc}"
        ) from None
    if printed:  # what urdfdom said about a model it built is still said
        print("\n".join(printed), file=sys.stderr)
    name = name or root.get("name") or "robot"
    model.name = name
    q0 = pin.neutral(model) if q0 is None else q0
    return Robot(
        name=name,
        model=model,
        urdf_xml=xml,
        floating_base=floating_base,
        q0=np.asarray(q0, dtype=float),
        frames=dict(frames or {}),
        source=source,
    )


def load_urdf(
    path: str | Path,
    *,
    floating_base: bool = False,
    name: str | None = None,
    package_dirs: Iterable[str | Path] = (),
) -> Robot:
    """Load any URDF through Pinocchio, with a fixed base or a free-flyer (``floating_base``).

    ``package://NAME/...`` mesh URIs are resolved against ``package_dirs``, the URDF's ancestor
    folders and an installed example-robot-data. q0 is Pinocchio's neutral configuration.
    """
    path = Path(path)
    if not path.is_file():
        raise RobotModelError(f"URDF file not found: {path}")
    try:
        xml = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotModelError(f"cannot read URDF {path}: {exc}") from None
    return load_urdf_string(
        xml,
        floating_base=floating_base,
        name=name,
        source=path.resolve(),
        package_dirs=[Path(p) for p in package_dirs],
    )
