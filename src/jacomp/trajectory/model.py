"""The precalculated trajectory in memory (`Trajectory`) and its validation, written once.

`validate` checks the samples whatever they come from: the constructor (errors are
`ShapeMismatch`, `NonFiniteValue`, `InvalidParameter`) and the file readers of
`jacomp.trajectory.files`, whose callback turns a problem at a sample and a column into a
`TrajectoryFormatError` naming the file, line and column. Units: seconds, radians (metres for
prismatic joints and the base position).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import non_negative, positive
from ..errors import InvalidParameter, JacompError, NonFiniteValue, ShapeMismatch, TrajectoryFormatError
from ..models.robot import FLOATING_BASE_NQ, Robot

__all__ = [
    "BASE_COLUMNS",
    "DISCRETE_PLAN",
    "INTEGRITY_KEYS",
    "METADATA_KEYS",
    "PLAN_PREFIX",
    "Fail",
    "Samples",
    "Tolerance",
    "Trajectory",
    "validate",
]

BASE_COLUMNS = ("base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw")
"""Base-pose columns in Pinocchio's free-flyer order: position (m), unit quaternion."""
DISCRETE_PLAN = ("_support", "_contact")
"""Endings of plan columns that hold discrete states (kept, not interpolated, by `resample`)."""

PLAN_PREFIX = "plan_"
"""Columns whose names start with this hold planner data (CoM, ZMP, soles, support), not joints."""
METADATA_KEYS: Mapping[str, str] = {
    "robot": "name of the robot model the trajectory was made for (informational)",
    "period": "sample period in seconds; when present every time step must match it",
    "generator": "what produced the trajectory (planner, script, version, parameters)",
    "zmp_residual": (
        "'median=<m> worst=<m>': median and worst distance in metres, over the samples, between the "
        "multibody ZMP of the motion and the plan's ZMP (plan_zmp_x, plan_zmp_y), as generated "
        "(informational)"
    ),
    "description": "free text",
}
"""The documented metadata keys; other keys are kept and written back unchanged."""

INTEGRITY_KEYS = ("samples", "sha256")
"""Header lines a CSV file gets on writing, checked on reading when present: the number of data
rows and the SHA-256 of their text (a file cut at a row boundary or edited is refused)."""

METADATA_KEY_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*")
PLAN_NAME_RE = re.compile(r"plan_[A-Za-z0-9_.\-]+")
_FORBIDDEN_IN_NAMES = frozenset(',"\n\r')
_UNIT_NORM_EXACT = 1e-14  # |‖q‖ - 1| below this is rounding: the quaternion is kept bit for bit
IN_MEMORY = "<trajectory>"  # stands for the path in errors about a trajectory not read from a file
QUATERNION = slice(3, 7)

Fail = Callable[[type[JacompError], str, "int | None", "str | None"], JacompError]
"""Builds the error for a problem: (the error class in memory, message, sample index or None,
column name or None). The file readers turn it into a `TrajectoryFormatError` at a line."""


@dataclass(frozen=True)
class Tolerance:
    """Tolerances of `read_trajectory` (all non-negative)."""

    T: float = 1e-6
    """Largest relative deviation |Δt_i - T| / T of a time step from the sample period T."""
    quaternion: float = 1e-6
    """Largest |‖q‖ - 1| of a base quaternion; within it the quaternion is normalised, beyond it
    the file is refused."""
    limit: float = 0.0
    """How far (rad, m for prismatic joints) a joint may exceed the model's position limits."""

    def __post_init__(self) -> None:
        for name in ("T", "quaternion", "limit"):
            object.__setattr__(self, name, non_negative(getattr(self, name), f"tolerance {name}"))


class Samples(NamedTuple):
    """Validated trajectory content: read-only float64 arrays and copies of the mappings."""

    t: NDArray[np.float64]
    joint_names: tuple[str, ...]
    q: NDArray[np.float64]
    base: NDArray[np.float64] | None
    plan: dict[str, NDArray[np.float64]]
    metadata: dict[str, str]


def validate(
    *,
    t: ArrayLike,
    joint_names: Sequence[str],
    q: ArrayLike,
    base: ArrayLike | None,
    plan: Mapping[str, ArrayLike],
    metadata: Mapping[str, str],
    fail: Fail,
    quaternion_tolerance: float = Tolerance().quaternion,
    check_time: Callable[[NDArray[np.float64]], None] | None = None,
) -> Samples:
    """Check and freeze a trajectory's samples; every problem is raised as ``fail`` builds it.

    Checks, in order: names, shapes, finiteness, at least 2 samples, strictly increasing t (then
    ``check_time``, e.g. the readers' uniform sampling), unit base quaternions (normalised within
    ``quaternion_tolerance``), plan names and metadata.
    """
    if isinstance(joint_names, str):
        raise fail(
            InvalidParameter,
            f"joint_names: expected a sequence of names, got the string {joint_names!r}",
            None,
            "joint_names",
        )
    names = tuple(joint_names)
    if not names:
        raise fail(ShapeMismatch, "joint_names: expected at least one joint", None, "joint_names")
    for name in names:
        if (problem := joint_name_problem(name)) is not None:
            raise fail(InvalidParameter, f"joint name {name!r} {problem}", None, "joint_names")
    if len(set(names)) != len(names):
        raise fail(InvalidParameter, f"joint_names has duplicates: {_duplicates(names)}", None, "joint_names")
    times = _frozen_array(t, "t", [("t", 0)], fail, ndim=1)
    n_samples = times.shape[0]
    if n_samples == 0:
        raise fail(ShapeMismatch, "no samples", None, None)
    if n_samples == 1:
        raise fail(
            ShapeMismatch, "only one sample; at least two are needed to define the sample period", 0, None
        )
    joints = _frozen_array(q, "q", list(zip(names, range(len(names)))), fail, shape=(n_samples, len(names)))
    poses = None
    if base is not None:
        columns = list(zip(BASE_COLUMNS, range(FLOATING_BASE_NQ)))
        poses = _frozen_array(base, "base", columns, fail, shape=(n_samples, FLOATING_BASE_NQ))
    planned = {}
    for name, values in dict(plan).items():
        if not isinstance(name, str) or not PLAN_NAME_RE.fullmatch(name):
            raise fail(
                InvalidParameter,
                f"plan name {name!r}: expected {PLAN_PREFIX!r} then letters, digits, _ . -",
                None,
                str(name),
            )
        planned[name] = _frozen_array(values, name, [(name, 0)], fail, shape=(n_samples,))
    steps = np.diff(times)
    if (steps <= 0.0).any():
        i = int(np.flatnonzero(steps <= 0.0)[0]) + 1
        raise fail(
            InvalidParameter,
            f"time {float(times[i])!r} s does not follow the previous sample's {float(times[i - 1])!r} s; "
            "time must increase strictly",
            i,
            "t",
        )
    if check_time is not None:
        check_time(times)
    if poses is not None:
        unit, deviation = _unit_quaternions(poses[:, QUATERNION])
        if (deviation > quaternion_tolerance).any():
            i = int(np.flatnonzero(deviation > quaternion_tolerance)[0])
            norm = float(np.linalg.norm(poses[i, QUATERNION]))
            raise fail(
                InvalidParameter,
                f"base quaternion (qx qy qz qw) = {poses[i, QUATERNION].tolist()} has norm "
                f"{norm:.9g}{' (a zero quaternion is no rotation)' if norm < 1e-6 else ''}, "
                f"not 1 within {quaternion_tolerance:g}",
                i,
                "base_qx",
            )
        if unit is not poses[:, QUATERNION]:
            poses = poses.copy()
            poses[:, QUATERNION] = unit
            poses.setflags(write=False)
    kept = dict(metadata)
    for key, value in kept.items():
        if (problem := metadata_problem(key, value)) is not None:
            raise fail(InvalidParameter, problem, None, "metadata")
    return Samples(times, names, joints, poses, planned, kept)


def _in_memory(cls: type[JacompError], message: str, sample: int | None, column: str | None) -> JacompError:
    """The constructor's errors: the class of the problem, its message, the sample if any."""
    return cls(message if sample is None else f"sample {sample}: {message}")


@dataclass(frozen=True, eq=False, repr=False, kw_only=True)
class Trajectory:
    """A precalculated trajectory q_t: joint positions sampled at times t, optionally the base
    pose and the planner's data.

    Arrays are read-only float64 copies; ``plan`` and ``metadata`` are copies. The constructor
    checks (`validate`) shapes, finiteness, strictly increasing ``t`` (N >= 2 samples), names, and
    unit base quaternions (normalised if within `Tolerance.quaternion` of 1). Uniform sampling is
    checked by `jacomp.trajectory.files.read_trajectory`.
    """

    t: NDArray[np.float64]
    """Sample times (N,), s, strictly increasing."""
    joint_names: tuple[str, ...]
    """Names of the n joints, the columns of ``q``."""
    q: NDArray[np.float64]
    """Joint positions (N, n), rad (m for prismatic joints)."""
    base: NDArray[np.float64] | None = None
    """Base pose (N, 7): x y z (m), qx qy qz qw (unit quaternion), Pinocchio's free-flyer order."""
    plan: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    """Planner data kept alongside (not joints): column name starting with ``plan_`` -> (N,)."""
    metadata: Mapping[str, str] = field(default_factory=dict)
    """One-line string values by key (see `METADATA_KEYS`); unknown keys are kept."""

    def __post_init__(self) -> None:
        samples = validate(
            t=self.t,
            joint_names=self.joint_names,
            q=self.q,
            base=self.base,
            plan=self.plan,
            metadata=self.metadata,
            fail=_in_memory,
        )
        for name, value in samples._asdict().items():
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return self.t.shape[0]

    def __repr__(self) -> str:
        return (
            f"Trajectory(N={len(self)}, joints={len(self.joint_names)}, T={self.T:g} s, "
            f"duration={self.duration:g} s, base={self.base is not None}, plan={list(self.plan)})"
        )

    @property
    def T(self) -> float:
        """Sample period T, s: the mean step (t[-1] - t[0]) / (N - 1)."""
        return float(self.t[-1] - self.t[0]) / (len(self) - 1)

    @property
    def duration(self) -> float:
        """t[-1] - t[0], s."""
        return float(self.t[-1] - self.t[0])

    def velocities(self) -> NDArray[np.float64]:
        """Joint velocities q̇_t (N, n), rad/s: central differences inside, second-order one-sided
        differences at the ends (first-order when N = 2)."""
        return np.gradient(self.q, self.t, axis=0, edge_order=2 if len(self) > 2 else 1)

    def for_robot(self, robot: Robot) -> Trajectory:
        """This trajectory with its joints in the order of ``robot.joint_names``.

        Raises `TrajectoryFormatError` if the joint names differ from the model's, or if the
        trajectory has a base pose and the robot a fixed base.
        """
        problem = robot_mismatch(robot, self.joint_names, has_base=self.base is not None)
        if problem is not None:
            raise TrajectoryFormatError(IN_MEMORY, problem[0])
        if self.joint_names == robot.joint_names:
            return self
        order = [self.joint_names.index(name) for name in robot.joint_names]
        return replace(self, joint_names=robot.joint_names, q=self.q[:, order])

    def configurations(self, robot: Robot) -> NDArray[np.float64]:
        """Full Pinocchio configurations (N, nq): the joints, and the base pose of the trajectory,
        or of ``robot.q0`` when it has none."""
        ordered = self.for_robot(robot)
        q = np.tile(robot.q0, (len(self), 1))
        q[:, robot.idx_q] = ordered.q
        if ordered.base is not None:
            q[:, :FLOATING_BASE_NQ] = ordered.base
        return q

    def resample(self, T: float) -> Trajectory:
        """The trajectory sampled every ``T`` seconds from t[0] (e.g. the paper's 4 ms).

        Joints, base position and plan columns are interpolated linearly, the base quaternion by
        slerp; discrete plan columns (names ending in ``_support`` or ``_contact``) take the
        nearest sample. The new samples cover [t[0], t[-1]]; metadata ``period`` is updated if
        present.
        """
        T = positive(T, "T (sample period, s)")
        count = math.floor(self.duration / T + 1e-9) + 1
        if count < 2:
            raise InvalidParameter(f"T = {T!r} s is longer than the duration {self.duration!r} s")
        t = self.t[0] + T * np.arange(count)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self) - 2)
        u = np.clip((t - self.t[i]) / (self.t[i + 1] - self.t[i]), 0.0, 1.0)

        def lerp(values: NDArray[np.float64]) -> NDArray[np.float64]:
            weight = u if values.ndim == 1 else u[:, None]
            return values[i] + weight * (values[i + 1] - values[i])

        base = None
        if self.base is not None:
            base = np.empty((count, FLOATING_BASE_NQ))
            base[:, :3] = lerp(self.base[:, :3])
            quaternions = self.base[:, QUATERNION]
            base[:, QUATERNION] = _slerp(quaternions[i], quaternions[i + 1], u)
        metadata = dict(self.metadata)
        if "period" in metadata:
            metadata["period"] = repr(T)
        return Trajectory(
            t=t,
            joint_names=self.joint_names,
            q=lerp(self.q),
            base=base,
            plan={
                name: values[np.where(u < 0.5, i, i + 1)] if name.endswith(DISCRETE_PLAN) else lerp(values)
                for name, values in self.plan.items()
            },
            metadata=metadata,
        )


# --- checks shared with the file formats ------------------------------------------------------


def joint_name_problem(name: object) -> str | None:
    """Why ``name`` cannot be a joint column (None if it can)."""
    if not isinstance(name, str) or not name:
        return "must be a non-empty string"
    if name != name.strip():
        return "must not begin or end with whitespace"
    if _FORBIDDEN_IN_NAMES & set(name):
        return "must not contain commas, double quotes or line breaks"
    if name == "t" or name in BASE_COLUMNS:
        return "is reserved for the time and base-pose columns"
    if name.startswith(PLAN_PREFIX):
        return f"must not start with {PLAN_PREFIX!r}, which marks plan columns"
    return None


def robot_mismatch(
    robot: Robot, names: list[str] | tuple[str, ...], *, has_base: bool
) -> tuple[str, str | None] | None:
    """(message, column) if joint ``names`` and ``has_base`` do not fit ``robot``, else None."""
    missing = [name for name in robot.joint_names if name not in names]
    unknown = [name for name in names if name not in robot.joint_names]
    if missing or unknown:
        return (
            f"the joint columns do not match {robot.name}: missing {missing}, unknown {unknown}; "
            f"{robot.name} has the joints {', '.join(robot.joint_names)}",
            unknown[0] if unknown else None,
        )
    if has_base and not robot.floating_base:
        return (f"{robot.name} has a fixed base, but the trajectory has base-pose columns", "base_x")
    return None


def metadata_problem(key: object, value: object) -> str | None:
    if not isinstance(key, str) or not METADATA_KEY_RE.fullmatch(key):
        return f"metadata key {key!r}: expected a letter or _ then letters, digits, _ . -"
    if not isinstance(value, str):
        return f"metadata {key!r}: expected a string value, got {type(value).__name__}"
    if "\n" in value or "\r" in value or value != value.strip():
        return f"metadata {key!r}: the value must be one line without leading or trailing whitespace"
    if key in INTEGRITY_KEYS:
        return f"metadata {key!r} is written by jacomp itself (the file's integrity); use another key"
    if key == "period":
        try:
            period = float(value)
        except ValueError:
            period = math.nan
        if not (math.isfinite(period) and period > 0.0):
            return f"metadata 'period' must be a positive number of seconds, got {value!r}"
    return None


def _duplicates(names: tuple[str, ...]) -> list[str]:
    return sorted({name for name in names if names.count(name) > 1})


def _frozen_array(
    value: ArrayLike,
    name: str,
    columns: list[tuple[str, int]],
    fail: Fail,
    *,
    ndim: int | None = None,
    shape: tuple[int, ...] | None = None,
) -> NDArray[np.float64]:
    """A read-only float64 copy of the array ``name``, checked for shape and finiteness; a value
    that is not finite is reported at its sample and column (``columns``: (name, index) of each
    column of a 2-D array, or the one name of a 1-D array)."""
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise fail(
            ShapeMismatch, f"{name}: expected an array of numbers, got {type(value).__name__}", None, name
        ) from None
    if ndim is not None and array.ndim != ndim:
        raise fail(
            ShapeMismatch, f"{name}: expected {ndim} dimension(s), got shape {array.shape}", None, name
        )
    if shape is not None and array.shape != shape:
        raise fail(ShapeMismatch, f"{name}: expected shape {shape}, got {array.shape}", None, name)
    if not np.isfinite(array).all():
        row, *rest = (int(i) for i in np.argwhere(~np.isfinite(array))[0])
        column = columns[rest[0] if rest else 0][0]
        value_at = float(array[(row, *rest)])
        raise fail(NonFiniteValue, f"{value_at!r} is not finite; values must be finite numbers", row, column)
    array.setflags(write=False)
    return array


def _unit_quaternions(quaternions: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(quaternions normalised, |‖q‖ - 1| of each); rows already unit to rounding stay as they are,
    so normalising is idempotent and files round-trip bit for bit."""
    norm = np.linalg.norm(quaternions, axis=1)
    deviation = np.abs(norm - 1.0)
    fix = deviation > _UNIT_NORM_EXACT
    if not fix.any():
        return quaternions, deviation
    unit = quaternions.copy()
    with np.errstate(invalid="ignore", divide="ignore"):  # a zero quaternion is refused by the caller
        unit[fix] /= norm[fix, None]
    return unit, deviation


def _slerp(q0: NDArray[np.float64], q1: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
    """Spherical linear interpolation of unit quaternions (M, 4) at fractions u (M,), shortest arc."""
    dot = np.sum(q0 * q1, axis=1)
    q1 = np.where(dot[:, None] < 0.0, -q1, q1)
    theta = np.arccos(np.minimum(np.abs(dot), 1.0))
    sin_theta = np.sin(theta)
    small = sin_theta < 1e-9  # nearly equal: normalised linear interpolation is exact enough
    safe = np.where(small, 1.0, sin_theta)
    w0 = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / safe)
    w1 = np.where(small, u, np.sin(u * theta) / safe)
    result = w0[:, None] * q0 + w1[:, None] * q1
    return result / np.linalg.norm(result, axis=1, keepdims=True)
