"""Robot description files: the per-robot facts (URDF, base, posture, frame roles) as TOML.

A description is a small TOML file::

    name = "talos"
    urdf = "example-robot-data:talos_data/robots/talos_reduced.urdf"
    floating_base = true

    [posture]                 # q0: either an SRDF reference configuration ...
    srdf = "example-robot-data:talos_data/srdf/talos.srdf"
    name = "half_sitting"
    # [posture.joints]        # ... or joint angles in radians (others stay at zero); a
                              # floating base is then raised until its lowest sole is at z = 0

    [frames]                  # roles -> frame names of the URDF (or of extra_frames)
    left_sole = "left_sole_link"

    [extra_frames.left_sole]  # optional: frames the URDF lacks, fixed to one of its frames
    parent = "left_ankle_roll_link"
    xyz = [0.035, 0.0, -0.03] # metres, in the parent frame
    rpy = [0.0, 0.0, 0.0]     # radians, optional

    [soles]                   # optional: the sole rectangle centred on each sole frame
    length = 0.2              # metres, along the sole frame's x
    width = 0.1               # metres, along its y

    [control]                 # optional: joint servo facts for simulation
    K_P = 3000.0              # N m/rad, PD stiffness that holds the robot
    K_D = 30.0                # N m s/rad
    armature = 0.0            # kg m², reflected rotor inertia per joint (optional)

    [walking]                 # optional: walking-compensation defaults (jacomp.walking)
    feedback = "com"          # the feedback law
    stepping = false          # step adjustment from the DCM (jacomp.walking.stepping), or a
                              # table of its StepAdjustment fields: {forward = 0.2, ...}
    learning_rate = 0.3       # any field of jacomp.walking.FeedbackGains
    safe_learning_rate = 1.0  # a measured safe limit, safe_<gain> (jacomp.walking.safety)

    [mounts]                  # optional, fixed base only: base rotations (roll, pitch, yaw)
    vertical = [1.5707963267948966, 0.0, 0.0]

Paths are relative to the description file; ``example-robot-data:`` points into that package.
"""

from __future__ import annotations

import math
import tomllib
import xml.etree.ElementTree as ET
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import FrameNotFound, RobotModelError
from .packages import example_robot_data_dir
from .robot import ControlDefaults, Robot, load_urdf_string

__all__ = ["builtin_robots", "load_robot"]

_ERD_PREFIX = "example-robot-data:"

POSTURE_TOLERANCE = 1e-6
"""How far (rad, m) a posture angle may be beyond its joint's limit (rounding in the file)."""


def _data_dir() -> Path:
    return Path(str(resources.files("jacomp.models") / "data"))


def builtin_robots() -> tuple[str, ...]:
    """Names of the robot descriptions shipped with jacomp."""
    return tuple(sorted(p.stem for p in _data_dir().glob("*.toml")))


_TYPES = {
    "name": (str, "a string"),
    "urdf": (str, "a path (a string)"),
    "floating_base": (bool, "true or false"),
    "posture": (dict, "a table"),
    "frames": (dict, "a table of role = frame name"),
    "extra_frames": (dict, "a table of frames"),
    "soles": (dict, "a table"),
    "control": (dict, "a table"),
    "walking": (dict, "a table"),
    "mounts": (dict, "a table of name = [roll, pitch, yaw]"),
}
"""The type of each top-level key of a description, and how to say it."""


def _check_types(desc: dict, path: Path) -> None:
    """Every known key has its TOML type (``floating_base = 'no'`` is refused, not truthy)."""
    for key, (kind, what) in _TYPES.items():
        if key in desc and not isinstance(desc[key], kind):
            raise RobotModelError(f"{path}: {key} must be {what}, got {desc[key]!r}")
    for role, frame in desc.get("frames", {}).items():
        if not isinstance(frame, str):
            raise RobotModelError(f"{path}: [frames] {role} must be a frame name (a string), got {frame!r}")
    for name, spec in desc.get("extra_frames", {}).items():
        if not isinstance(spec, dict):
            raise RobotModelError(
                f"{path}: [extra_frames.{name}] must be a table with parent, xyz and optionally rpy, "
                f"got {spec!r}"
            )
    posture = desc.get("posture", {})
    for key in ("srdf", "name"):
        if key in posture and not isinstance(posture[key], str):
            raise RobotModelError(f"{path}: [posture] {key} must be a string, got {posture[key]!r}")
    joints = posture.get("joints", {})
    if not isinstance(joints, dict):
        raise RobotModelError(f"{path}: [posture.joints] must be a table of joint = angle, got {joints!r}")
    for joint, angle in joints.items():
        if isinstance(angle, bool) or not isinstance(angle, (int, float)) or not math.isfinite(angle):
            raise RobotModelError(
                f"{path}: [posture.joints] {joint} must be a finite angle in rad (or m), got {angle!r}"
            )


def _resolve(reference: str, base_dir: Path) -> Path:
    if reference.startswith(_ERD_PREFIX):
        path = example_robot_data_dir() / reference[len(_ERD_PREFIX) :]
    else:
        path = base_dir / reference
    if not path.is_file():
        raise RobotModelError(f"file not found: {path} (from {reference!r})")
    return path


def _mounted(xml: str, rpy: list[float], where: str) -> str:
    """Rotate the base of a fixed-base URDF: compose ``rpy`` into the joints on its root link."""
    numbers = isinstance(rpy, list) and all(
        isinstance(a, (int, float)) and not isinstance(a, bool) for a in rpy
    )
    if not numbers or len(rpy) != 3 or not all(math.isfinite(float(a)) for a in rpy):
        raise RobotModelError(f"{where}: a mount is [roll, pitch, yaw] in radians, got {rpy}")
    root = ET.fromstring(xml)
    children = {_link(j, "child") for j in root.iter("joint")}
    base = next(link.get("name") for link in root.iter("link") if link.get("name") not in children)
    rotation = pin.rpy.rpyToMatrix(*map(float, rpy))
    for joint in root.iter("joint"):
        if _link(joint, "parent") != base:
            continue
        origin = joint.find("origin")
        if origin is None:
            origin = ET.SubElement(joint, "origin")
        xyz = np.array(origin.get("xyz", "0 0 0").split(), dtype=float)
        old = pin.rpy.rpyToMatrix(*np.array(origin.get("rpy", "0 0 0").split(), dtype=float))
        origin.set("xyz", " ".join(repr(float(v)) for v in rotation @ xyz))
        origin.set("rpy", " ".join(repr(float(v)) for v in pin.rpy.matrixToRpy(rotation @ old)))
    return ET.tostring(root, encoding="unicode")


def _link(joint: ET.Element, end: str) -> str | None:
    """The link named by a URDF joint's ``<parent>`` or ``<child>``; an element without one is
    the URDF reader's to refuse (`RobotModelError`)."""
    element = joint.find(end)
    if element is None:
        raise RobotModelError(f"joint {joint.get('name')!r} has no <{end}> link")
    return element.get("link")


def description_files(name: str | Path) -> list[Path]:
    """The files a description file reads (the URDF, the SRDF), for a command that must not
    write over them; [] for a built-in name or a description that does not parse (loading it
    says why)."""
    path = Path(name)
    if path.suffix != ".toml" or not path.is_file():
        return []
    try:
        desc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return []
    references = [
        desc.get("urdf"),
        desc.get("posture", {}).get("srdf") if isinstance(desc.get("posture"), dict) else None,
    ]
    files = []
    for reference in references:
        if isinstance(reference, str):
            try:
                files.append(_resolve(reference, path.parent))
            except RobotModelError:
                pass
    return files


def load_robot(name: str | Path, *, mount: str | None = None) -> Robot:
    """Load a robot from a description: a built-in name (see `builtin_robots`) or a TOML path.

    ``mount`` selects one of the description's base rotations (scara4: ``"vertical"``).
    """
    path = Path(name)
    if path.suffix != ".toml" or not path.is_file():
        path = _data_dir() / f"{name}.toml"
        if not path.is_file():
            raise RobotModelError(
                f"unknown robot {str(name)!r}: expected a description file (.toml) or one of "
                f"{', '.join(builtin_robots())}"
            )
    try:
        desc = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise RobotModelError(f"{path}: malformed description: {exc}") from None
    except UnicodeDecodeError as exc:
        raise RobotModelError(f"{path}: not a TOML description (not UTF-8 text: {exc.reason})") from None
    for key in ("name", "urdf"):
        if key not in desc:
            raise RobotModelError(f"{path}: missing key {key!r}")
    _check_types(desc, path)
    urdf = _resolve(desc["urdf"], path.parent)
    try:
        xml = urdf.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotModelError(f"cannot read URDF {urdf}: {exc}") from None
    floating_base = desc.get("floating_base", False)
    mounts = desc.get("mounts", {})
    if mount is not None:
        if mount not in mounts:
            raise RobotModelError(
                f"{desc['name']} has no mount {mount!r}; its mounts are: {', '.join(mounts) or 'none'}"
            )
        if floating_base:
            raise RobotModelError(f"{path}: mounts are for fixed-base robots")
        xml = _mounted(xml, mounts[mount], str(path))
    robot = load_urdf_string(xml, floating_base=floating_base, name=desc["name"], source=urdf)
    _add_frames(robot, desc.get("extra_frames", {}), path)
    frames = desc.get("frames", {})
    try:  # a role naming a frame the URDF lacks is an error of this file
        q0 = _posture(robot, desc.get("posture", {}), frames, path)
        return Robot(
            name=robot.name,
            model=robot.model,
            urdf_xml=robot.urdf_xml,
            floating_base=floating_base,
            q0=q0,
            frames=frames,
            source=urdf,
            sole_size=_sole_size(desc.get("soles"), path),
            control=_control(desc.get("control"), path),
            walking=_walking(desc.get("walking", {}), path),
        )
    except FrameNotFound as exc:
        raise RobotModelError(f"{path}: [frames]: {exc}") from None


def _control(control: dict | None, path: Path) -> ControlDefaults | None:
    if control is None:
        return None
    try:
        raw = (control["K_P"], control["K_D"], control.get("armature", 0.0))
        if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in raw):
            raise TypeError
        values = ControlDefaults(*map(float, raw))
    except (KeyError, TypeError, ValueError):
        raise RobotModelError(f"{path}: [control] needs K_P and K_D (and optionally armature)") from None
    if not all(math.isfinite(v) for v in values) or values.K_P <= 0 or values.K_D <= 0 or values.armature < 0:
        raise RobotModelError(f"{path}: [control] K_P, K_D must be positive, armature >= 0; got {values}")
    return values


def _walking(walking: dict, path: Path) -> dict[str, float | str | bool | dict[str, float]]:
    """``[walking]``: ``feedback`` (a name), ``stepping`` (true, false or a table of numbers) and
    numbers; `jacomp.walking` checks the names."""
    values: dict[str, float | str | bool | dict[str, float]] = {}
    for key, value in walking.items():
        if key == "feedback":
            if not isinstance(value, str):
                raise RobotModelError(f"{path}: [walking] feedback must be a law's name, got {value!r}")
            values[key] = value
        elif key == "stepping" and isinstance(value, dict):
            values[key] = {name: _walking_number(v, f"stepping.{name}", path) for name, v in value.items()}
        elif key == "stepping":
            if not isinstance(value, bool):
                raise RobotModelError(
                    f"{path}: [walking] stepping must be true, false or a table of step adjustment "
                    f"fields, got {value!r}"
                )
            values[key] = value
        else:
            values[key] = _walking_number(value, key, path)
    return values


def _walking_number(value: object, key: str, path: Path) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RobotModelError(f"{path}: [walking] {key} must be a finite number, got {value!r}")
    return float(value)


def _sole_size(soles: dict | None, path: Path) -> tuple[float, float] | None:
    if soles is None:
        return None
    try:
        size = (float(soles["length"]), float(soles["width"]))
    except (KeyError, TypeError, ValueError):
        raise RobotModelError(f"{path}: [soles] needs length and width in metres") from None
    if not all(math.isfinite(v) and v > 0 for v in size):
        raise RobotModelError(f"{path}: sole length and width must be positive, got {size}")
    return size


def _add_frames(robot: Robot, extra: dict, path: Path) -> None:
    """Add the description's extra frames (e.g. soles) to the Pinocchio model as OP_FRAMEs."""
    model = robot.model
    for name, spec in extra.items():
        if model.existFrame(name):
            raise RobotModelError(f"{path}: extra frame {name!r} already exists in the URDF")
        try:
            parent = robot.frame_id(spec["parent"])
            xyz = np.array(spec["xyz"], dtype=float)
            rpy = np.array(spec.get("rpy", [0.0, 0.0, 0.0]), dtype=float)
        except (KeyError, TypeError, ValueError) as exc:
            raise RobotModelError(
                f"{path}: extra frame {name!r} needs parent (a frame), xyz [m] and optionally rpy "
                f"[rad]: {exc}"
            ) from None
        if xyz.shape != (3,) or rpy.shape != (3,) or not np.isfinite([*xyz, *rpy]).all():
            raise RobotModelError(f"{path}: extra frame {name!r}: xyz and rpy take 3 finite numbers")
        parent_frame = model.frames[parent]
        placement = parent_frame.placement * pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)
        model.addFrame(pin.Frame(name, parent_frame.parentJoint, parent, placement, pin.FrameType.OP_FRAME))


def _posture(robot: Robot, posture: dict, frames: dict, path: Path) -> np.ndarray:
    model = robot.model
    if "srdf" in posture:
        srdf = _resolve(posture["srdf"], path.parent)
        try:
            pin.loadReferenceConfigurations(model, str(srdf), False)
        except (RuntimeError, ValueError) as exc:
            raise RobotModelError(f"{srdf}: not a valid SRDF: {exc}") from None
        wanted = posture.get("name", "")
        available = [entry.key() for entry in model.referenceConfigurations]
        if wanted not in available:
            raise RobotModelError(
                f"{srdf}: no reference configuration {wanted!r}; it has: {', '.join(available)}"
            )
        return np.array(model.referenceConfigurations[wanted], dtype=float)
    q0 = pin.neutral(model)
    for joint, angle in posture.get("joints", {}).items():
        if joint not in robot.joint_names:
            raise RobotModelError(
                f"{path}: posture names unknown joint {joint!r}; joints: {', '.join(robot.joint_names)}"
            )
        index = model.joints[model.getJointId(joint)].idx_q
        lower, upper = model.lowerPositionLimit[index], model.upperPositionLimit[index]
        if lower < upper and not lower - POSTURE_TOLERANCE <= angle <= upper + POSTURE_TOLERANCE:
            raise RobotModelError(
                f"{path}: [posture.joints] {joint} = {angle:g} is beyond its limit [{lower:g}, {upper:g}]"
            )
        q0[index] = float(angle)
    soles = [frames[role] for role in ("left_sole", "right_sole") if role in frames]
    if robot.floating_base and soles:
        q0[2] -= min(robot.frame_placement(q0, sole).translation[2] for sole in soles)
    return q0
