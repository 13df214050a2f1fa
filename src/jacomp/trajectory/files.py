"""Precalculated trajectories in memory (`Trajectory`) and on disk (CSV, NPZ).

The file format is described in docs/trajectory-format.md. Units: seconds, radians (metres for
prismatic joints and the base position).
"""

from __future__ import annotations

import hashlib
import io
import math
import os
import re
import warnings
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Literal, NamedTuple, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import non_negative, positive
from ..atomic import write_atomic, write_atomic_bytes
from ..errors import InvalidParameter, NonFiniteValue, ShapeMismatch, TrajectoryFormatError
from ..models.robot import FLOATING_BASE_NQ, Robot

__all__ = [
    "BASE_COLUMNS",
    "FORMAT_VERSION",
    "INTEGRITY_KEYS",
    "METADATA_KEYS",
    "PLAN_PREFIX",
    "JointLimitWarning",
    "LimitPolicy",
    "Tolerance",
    "Trajectory",
    "read_trajectory",
    "write_trajectory",
]

FORMAT_VERSION = 1
"""Version written in the first comment line, ``# jacomp trajectory v1``."""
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

LimitPolicy = Literal["error", "warn", "ignore"]
"""What `read_trajectory` does with joint values outside the model's position limits."""

INTEGRITY_KEYS = ("samples", "sha256")
"""Header lines a CSV file gets on writing, checked on reading when present: the number of data
rows and the SHA-256 of their text (a file cut at a row boundary or edited is refused)."""

_FORMAT_LINE = f"jacomp trajectory v{FORMAT_VERSION}"
_FORMAT_RE = re.compile(r"jacomp trajectory v(\S+)")
_METADATA_RE = re.compile(r"([A-Za-z_][A-Za-z0-9_.\-]*)\s*:\s*(.*)")
_METADATA_KEY_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*")
_PLAN_NAME_RE = re.compile(r"plan_[A-Za-z0-9_.\-]+")
_FORBIDDEN_IN_NAMES = frozenset(',"\n\r')
_UNIT_NORM_EXACT = 1e-14  # |‖q‖ - 1| below this is rounding: the quaternion is kept bit for bit
_IN_MEMORY = "<trajectory>"  # stands for the path in errors about a trajectory not read from a file
_QUATERNION = slice(3, 7)


class JointLimitWarning(UserWarning):
    """A trajectory read with ``limits="warn"`` has joint values outside the model's limits."""


@dataclass(frozen=True)
class Tolerance:
    """Tolerances of `read_trajectory` (all non-negative)."""

    period: float = 1e-6
    """Largest relative deviation |Δt_i - T| / T of a time step from the sample period T."""
    quaternion: float = 1e-6
    """Largest |‖q‖ - 1| of a base quaternion; within it the quaternion is normalised, beyond it
    the file is refused."""
    limit: float = 0.0
    """How far (rad, m for prismatic joints) a joint may exceed the model's position limits."""

    def __post_init__(self) -> None:
        for name in ("period", "quaternion", "limit"):
            object.__setattr__(self, name, non_negative(getattr(self, name), f"tolerance {name}"))


@dataclass(frozen=True, eq=False, repr=False, kw_only=True)
class Trajectory:
    """A precalculated trajectory q_t: joint positions sampled at times t, optionally the base
    pose and the planner's data.

    Arrays are read-only float64 copies; ``plan`` and ``metadata`` are copies. The constructor
    checks shapes, finiteness, strictly increasing ``t`` (N >= 2 samples), names, and unit base
    quaternions (normalised if within `Tolerance.quaternion` of 1). Uniform sampling is checked
    by `read_trajectory`.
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
        t = _frozen_array(self.t, "t", ndim=1)
        if t.shape[0] < 2:
            raise ShapeMismatch(f"t: expected at least 2 samples, got {t.shape[0]}")
        steps = np.diff(t)
        if (steps <= 0.0).any():
            i = int(np.flatnonzero(steps <= 0.0)[0]) + 1
            raise InvalidParameter(
                f"t must increase strictly; t[{i}] = {float(t[i])!r} s follows {float(t[i - 1])!r} s"
            )
        n_samples = t.shape[0]
        if isinstance(self.joint_names, str):  # type: ignore[unreachable]  # user input, typed or not
            raise InvalidParameter(
                f"joint_names: expected a sequence of names, got the string {self.joint_names!r}"
            )
        names = tuple(self.joint_names)
        if not names:
            raise ShapeMismatch("joint_names: expected at least one joint")
        for name in names:
            if (problem := _joint_name_problem(name)) is not None:
                raise InvalidParameter(f"joint name {name!r} {problem}")
        if len(set(names)) != len(names):
            raise InvalidParameter(f"joint_names has duplicates: {_duplicates(names)}")
        q = _frozen_array(self.q, "q", shape=(n_samples, len(names)))
        base = None
        if self.base is not None:
            base = _frozen_array(self.base, "base", shape=(n_samples, FLOATING_BASE_NQ))
            quaternions = base[:, _QUATERNION]
            unit, deviation = _unit_quaternions(quaternions)
            limit = Tolerance().quaternion
            if (deviation > limit).any():
                i = int(np.flatnonzero(deviation > limit)[0])
                raise InvalidParameter(
                    f"base quaternion at sample {i} has norm {1.0 + deviation[i]:.9g}; expected a unit "
                    f"quaternion (qx qy qz qw) within {limit:g}"
                )
            if unit is not quaternions:
                base = base.copy()
                base[:, _QUATERNION] = unit
                base.setflags(write=False)
        plan = {}
        for name, values in dict(self.plan).items():
            if not isinstance(name, str) or not _PLAN_NAME_RE.fullmatch(name):
                raise InvalidParameter(
                    f"plan name {name!r}: expected {PLAN_PREFIX!r} then letters, digits, _ . -"
                )
            plan[name] = _frozen_array(values, f"plan[{name!r}]", shape=(n_samples,))
        metadata = dict(self.metadata)
        for key, value in metadata.items():
            if (problem := _metadata_problem(key, value)) is not None:
                raise InvalidParameter(problem)
        for field_name, field_value in [("t", t), ("joint_names", names), ("q", q), ("base", base)]:
            object.__setattr__(self, field_name, field_value)
        object.__setattr__(self, "plan", plan)
        object.__setattr__(self, "metadata", metadata)

    def __len__(self) -> int:
        return self.t.shape[0]

    def __repr__(self) -> str:
        return (
            f"Trajectory(N={len(self)}, joints={len(self.joint_names)}, period={self.period:g} s, "
            f"duration={self.duration:g} s, base={self.base is not None}, plan={list(self.plan)})"
        )

    @property
    def period(self) -> float:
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
        problem = _robot_mismatch(robot, self.joint_names, has_base=self.base is not None)
        if problem is not None:
            raise TrajectoryFormatError(_IN_MEMORY, problem[0])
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

    def resample(self, period: float) -> Trajectory:
        """The trajectory sampled every ``period`` seconds from t[0] (e.g. the paper's 4 ms).

        Joints, base position and plan columns are interpolated linearly, the base quaternion by
        slerp; discrete plan columns (names ending in ``_support`` or ``_contact``) take the
        nearest sample. The new samples cover [t[0], t[-1]]; metadata ``period`` is updated if
        present.
        """
        period = positive(period, "period (s)")
        count = math.floor(self.duration / period + 1e-9) + 1
        if count < 2:
            raise InvalidParameter(f"period {period!r} s is longer than the duration {self.duration!r} s")
        t = self.t[0] + period * np.arange(count)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self) - 2)
        u = np.clip((t - self.t[i]) / (self.t[i + 1] - self.t[i]), 0.0, 1.0)

        def lerp(values: NDArray[np.float64]) -> NDArray[np.float64]:
            weight = u if values.ndim == 1 else u[:, None]
            return values[i] + weight * (values[i + 1] - values[i])

        base = None
        if self.base is not None:
            base = np.empty((count, FLOATING_BASE_NQ))
            base[:, :3] = lerp(self.base[:, :3])
            quaternions = self.base[:, _QUATERNION]
            base[:, _QUATERNION] = _slerp(quaternions[i], quaternions[i + 1], u)
        metadata = dict(self.metadata)
        if "period" in metadata:
            metadata["period"] = repr(period)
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


def read_trajectory(
    path: str | os.PathLike[str],
    *,
    robot: Robot | None = None,
    limits: LimitPolicy = "error",
    tolerance: Tolerance = Tolerance(),
) -> Trajectory:
    """Read and validate a trajectory file (``.csv`` or ``.npz``, see docs/trajectory-format.md).

    With ``robot`` the joint names must be the model's actuated joints (in any order; the result
    follows ``robot.joint_names``), base columns are refused for a fixed base, and joint values are
    checked against the model's position limits according to ``limits`` (``"warn"`` issues a
    `JointLimitWarning`). Without ``robot`` the joints keep the file's order and limits are not
    checked. Every problem raises `TrajectoryFormatError` naming the file, line and column.
    """
    if limits not in get_args(LimitPolicy):
        raise InvalidParameter(f"limits must be one of {get_args(LimitPolicy)}, got {limits!r}")
    if not isinstance(tolerance, Tolerance):
        raise InvalidParameter(f"tolerance must be a Tolerance, got {tolerance!r}")
    path = Path(path)
    kind = _file_kind(path)
    table, layout = (_parse_csv if kind == "csv" else _parse_npz)(path, robot)
    base = _check_samples(table, layout, tolerance)
    if robot is not None and limits != "ignore":
        violation = _limit_violation(table, layout, robot, tolerance.limit)
        if violation is not None and limits == "error":
            raise violation
        if violation is not None:
            warnings.warn(str(violation), JointLimitWarning, stacklevel=2)
    names = [table.header[j] for j in layout.joints]
    if robot is not None:
        column_of = dict(zip(names, layout.joints))
        names = list(robot.joint_names)
        columns = [column_of[name] for name in names]
    else:
        columns = layout.joints
    return Trajectory(
        t=table.data[:, 0],
        joint_names=tuple(names),
        q=table.data[:, columns],
        base=base,
        plan={table.header[j]: table.data[:, j] for j in layout.plan},
        metadata=table.metadata,
    )


def write_trajectory(trajectory: Trajectory, path: str | os.PathLike[str]) -> Path:
    """Write ``trajectory`` as CSV or NPZ according to the suffix of ``path``; returns the path.

    Reading the file back gives the same trajectory bit for bit (CSV floats are written as their
    shortest round-trip representation).
    """
    if not isinstance(trajectory, Trajectory):
        raise InvalidParameter(f"expected a Trajectory, got {type(trajectory).__name__}")
    path = Path(path)
    if _file_kind(path) == "csv":
        write_atomic(path, _csv_text(trajectory))
    else:
        arrays: dict[str, NDArray] = {
            "format": np.array(_FORMAT_LINE),
            "t": trajectory.t,
            "joint_names": np.array(trajectory.joint_names, dtype=str),
            "q": trajectory.q,
            "metadata": np.array(list(trajectory.metadata.items()), dtype=str).reshape(-1, 2),
        }
        if trajectory.base is not None:
            arrays["base"] = trajectory.base
        arrays.update(trajectory.plan)
        buffer = io.BytesIO()
        np.savez_compressed(buffer, allow_pickle=False, **arrays)
        write_atomic_bytes(path, buffer.getvalue())  # the old file or the whole new one, never half
    return path


# --- reading ----------------------------------------------------------------------------------


class _Layout(NamedTuple):
    """Column indices of a table: joints (file order), base (in `BASE_COLUMNS` order), plan."""

    joints: list[int]
    base: list[int] | None
    plan: list[int]


@dataclass
class _Table:
    """A file's content before validation of the samples: one column per header name."""

    path: str
    header: list[str]
    data: NDArray[np.float64]  # (N, columns)
    lines: list[int] | None  # 1-based line of each sample (CSV); None for NPZ
    header_line: int | None
    metadata: dict[str, str]
    metadata_lines: dict[str, int]

    def error(
        self, message: str, *, row: int | None = None, column: str | None = None
    ) -> TrajectoryFormatError:
        """An error at sample ``row`` (its line for CSV), or at the header when ``row`` is None."""
        if row is None:
            return TrajectoryFormatError(self.path, message, line=self.header_line, column=column)
        if self.lines is None:
            return TrajectoryFormatError(self.path, f"sample {row}: {message}", column=column)
        return TrajectoryFormatError(self.path, message, line=self.lines[row], column=column)


ErrorAt = Callable[..., TrajectoryFormatError]


def _file_kind(path: Path) -> Literal["csv", "npz"]:
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return "csv"
    if suffix == ".npz":
        return "npz"
    raise TrajectoryFormatError(
        str(path), f"unsupported file type {path.suffix or '(no suffix)'!r}; use .csv or .npz"
    )


def _parse_csv(path: Path, robot: Robot | None) -> tuple[_Table, _Layout]:
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise TrajectoryFormatError(name, f"cannot read the file: {exc}") from None
    metadata: dict[str, str] = {}
    metadata_lines: dict[str, int] = {}
    header: list[str] | None = None
    layout: _Layout | None = None
    header_line = 0
    rows: list[list[float]] = []
    raw_rows: list[str] = []
    lines: list[int] = []
    for number, raw in enumerate(text.split("\n"), start=1):
        line = raw.rstrip("\r")
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            if header is not None:
                raise TrajectoryFormatError(
                    name, "comment lines are allowed only before the header row", line=number
                )
            _parse_comment(stripped[1:].strip(), name, number, metadata, metadata_lines)
            continue
        if header is None:
            header, header_line = [cell.strip() for cell in line.split(",")], number
            layout = _layout(header, robot, partial(TrajectoryFormatError, name, line=number))
            continue
        cells = line.split(",")
        if len(cells) != len(header):
            missing = header[len(cells)] if len(cells) < len(header) else None
            raise TrajectoryFormatError(
                name,
                f"expected {len(header)} cells as in the header (line {header_line}), got {len(cells)}",
                line=number,
                column=missing,
            )
        try:
            values = [float(cell) for cell in cells]
        except ValueError:
            values = []
        if len(values) != len(cells) or not all(map(math.isfinite, values)):
            _raise_bad_cell(cells, header, name, number)
        rows.append(values)
        raw_rows.append(line)
        lines.append(number)
    if header is None or layout is None:
        message = "the file has only comments, no header row" if text.strip() else "the file is empty"
        raise TrajectoryFormatError(name, message)
    _check_integrity(name, metadata, metadata_lines, raw_rows)
    data = np.array(rows, dtype=np.float64).reshape(len(rows), len(header))
    table = _Table(name, header, data, lines, header_line, metadata, metadata_lines)
    return table, layout


def _parse_comment(
    body: str, path: str, number: int, metadata: dict[str, str], metadata_lines: dict[str, int]
) -> None:
    """Record a ``# key: value`` line; the format line is checked; other comments are free text."""
    if match := _FORMAT_RE.fullmatch(body):
        if match.group(1) != str(FORMAT_VERSION):
            raise TrajectoryFormatError(
                path,
                f"unsupported format version v{match.group(1)}; this jacomp reads v{FORMAT_VERSION}",
                line=number,
            )
        return
    match = _METADATA_RE.fullmatch(body)
    if match is None:
        return
    key, value = match.group(1), match.group(2)
    if key in metadata:
        raise TrajectoryFormatError(
            path, f"metadata key {key!r} repeats line {metadata_lines[key]}", line=number
        )
    if key not in INTEGRITY_KEYS and (problem := _metadata_problem(key, value)) is not None:
        raise TrajectoryFormatError(path, problem, line=number)
    metadata[key] = value
    metadata_lines[key] = number


def _raise_bad_cell(cells: list[str], header: list[str], path: str, number: int) -> None:
    for cell, column in zip(cells, header):
        try:
            value = float(cell)
        except ValueError:
            shown = repr(cell.strip()) if cell.strip() else "an empty cell"
            raise TrajectoryFormatError(
                path, f"expected a number, got {shown}", line=number, column=column
            ) from None
        if not math.isfinite(value):
            raise TrajectoryFormatError(
                path,
                f"{cell.strip()!r} is not finite; values must be finite numbers",
                line=number,
                column=column,
            )


def _parse_npz(path: Path, robot: Robot | None) -> tuple[_Table, _Layout]:
    name = str(path)
    try:
        archive = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise TrajectoryFormatError(name, f"cannot read the file as NPZ: {exc}") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise TrajectoryFormatError(name, "not an NPZ archive (a single .npy array?)")
    try:
        with archive:
            arrays = {key: archive[key] for key in archive.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise TrajectoryFormatError(name, f"cannot read an array of the NPZ archive: {exc}") from None

    def fail(message: str, *, column: str | None = None) -> TrajectoryFormatError:
        return TrajectoryFormatError(name, message, column=column)

    if "format" in arrays:
        stated = arrays["format"]
        match = _FORMAT_RE.fullmatch(str(stated)) if stated.dtype.kind == "U" and stated.ndim == 0 else None
        if match is None:
            raise fail(f"expected the text {_FORMAT_LINE!r}, got {stated!r}", column="format")
        if match.group(1) != str(FORMAT_VERSION):
            raise fail(f"unsupported format version v{match.group(1)}; this jacomp reads v{FORMAT_VERSION}")
    for required in ("t", "joint_names", "q"):
        if required not in arrays:
            raise fail(f"missing the array {required!r}; the archive has {sorted(arrays)}")
    unexpected = [
        k
        for k in arrays
        if k not in ("format", "t", "joint_names", "q", "base", "metadata") and not k.startswith(PLAN_PREFIX)
    ]
    if unexpected:
        raise fail(f"unexpected arrays {unexpected}; expected t, joint_names, q, base, metadata, plan_*")
    t = _npz_numeric(arrays["t"], "t", fail, ndim=1)
    n_samples = t.shape[0]
    joint_names = arrays["joint_names"]
    if joint_names.dtype.kind != "U" or joint_names.ndim != 1:
        raise fail(
            f"expected a 1-D array of strings, got {joint_names.dtype} of shape {joint_names.shape}",
            column="joint_names",
        )
    names = [str(n) for n in joint_names]
    for joint in names:
        if (problem := _joint_name_problem(joint)) is not None:
            raise fail(f"joint name {joint!r} {problem}", column="joint_names")
    q = _npz_numeric(arrays["q"], "q", fail, ndim=2, shape=(n_samples, len(names)))
    columns = [t[:, None], q]
    header = ["t", *names]
    if "base" in arrays:
        columns.append(
            _npz_numeric(arrays["base"], "base", fail, ndim=2, shape=(n_samples, FLOATING_BASE_NQ))
        )
        header += BASE_COLUMNS
    for key, values in arrays.items():
        if key.startswith(PLAN_PREFIX):
            columns.append(_npz_numeric(values, key, fail, ndim=1, shape=(n_samples,))[:, None])
            header.append(key)
    metadata: dict[str, str] = {}
    if "metadata" in arrays:
        entries = arrays["metadata"]
        if entries.dtype.kind != "U" or entries.ndim != 2 or entries.shape[1] != 2:
            raise fail(
                f"expected a (k, 2) array of strings, got {entries.dtype} of shape {entries.shape}",
                column="metadata",
            )
        for key, value in entries.tolist():
            if key in metadata:
                raise fail(f"metadata key {key!r} appears twice", column="metadata")
            if (problem := _metadata_problem(key, value)) is not None:
                raise fail(problem, column="metadata")
            metadata[key] = value
    layout = _layout(header, robot, fail)
    data = np.hstack(columns).astype(np.float64, copy=False)
    table = _Table(name, header, data, None, None, metadata, {})
    if n_samples and not np.isfinite(data).all():
        row, col = np.argwhere(~np.isfinite(data))[0]
        raise table.error(
            f"{float(data[row, col])!r} is not finite; values must be finite numbers",
            row=int(row),
            column=header[col],
        )
    return table, layout


def _npz_numeric(
    array: NDArray, name: str, fail: ErrorAt, *, ndim: int, shape: tuple[int, ...] | None = None
) -> NDArray[np.float64]:
    if array.dtype.kind not in "iuf":
        raise fail(f"expected real numbers, got dtype {array.dtype}", column=name)
    if array.ndim != ndim or (shape is not None and array.shape != shape):
        expected = shape if shape is not None else f"{ndim} dimension(s)"
        raise fail(f"expected shape {expected}, got {array.shape}", column=name)
    return array.astype(np.float64, copy=False)


def _layout(header: list[str], robot: Robot | None, fail: ErrorAt) -> _Layout:
    """Classify the header's columns and check them against ``robot``."""
    if header[0] != "t":
        raise fail(f"the first column must be 't' (time, s), got {header[0]!r}", column=header[0] or None)
    seen: dict[str, int] = {}
    for j, name in enumerate(header):
        if not name:
            raise fail(f"header cell {j + 1} is empty")
        if name in seen:
            raise fail(f"duplicate column {name!r} (header cells {seen[name] + 1} and {j + 1})", column=name)
        seen[name] = j
    joints, plan = [], []
    for j, name in enumerate(header[1:], start=1):
        if name.startswith(PLAN_PREFIX):
            if not _PLAN_NAME_RE.fullmatch(name):
                raise fail(f"a plan column name is {PLAN_PREFIX!r} then letters, digits, _ . -", column=name)
            plan.append(j)
        elif name not in BASE_COLUMNS:
            if (problem := _joint_name_problem(name)) is not None:
                raise fail(f"joint name {problem}", column=name)
            joints.append(j)
    present = [name for name in BASE_COLUMNS if name in seen]
    if present and len(present) < len(BASE_COLUMNS):
        missing = [name for name in BASE_COLUMNS if name not in seen]
        raise fail(
            f"incomplete base pose: has {', '.join(present)} but not {', '.join(missing)}; "
            f"a base pose needs all of {', '.join(BASE_COLUMNS)}"
        )
    if not joints:
        raise fail("no joint columns")
    if robot is not None:
        mismatch = _robot_mismatch(robot, [header[j] for j in joints], has_base=bool(present))
        if mismatch is not None:
            raise fail(mismatch[0], column=mismatch[1])
    base = [seen[name] for name in BASE_COLUMNS] if present else None
    return _Layout(joints, base, plan)


def _check_samples(table: _Table, layout: _Layout, tolerance: Tolerance) -> NDArray[np.float64] | None:
    """Check sample count, time and base quaternions; return the base pose (N, 7), normalised."""
    n_samples = table.data.shape[0]
    if n_samples == 0:
        raise table.error("no samples after the header" if table.lines is not None else "no samples")
    if n_samples == 1:
        raise table.error("only one sample; at least two are needed to define the sample period", row=0)
    t = table.data[:, 0]
    steps = np.diff(t)
    if (steps <= 0.0).any():
        i = int(np.flatnonzero(steps <= 0.0)[0]) + 1
        raise table.error(
            f"time {float(t[i])!r} s does not follow the previous sample's {float(t[i - 1])!r} s; "
            "time must increase strictly",
            row=i,
            column="t",
        )
    if "period" in table.metadata:
        period = float(table.metadata["period"])
        line = table.metadata_lines.get("period")
        reference = "the stated period" + (f" (line {line})" if line is not None else " (metadata)")
    else:
        period = float(np.median(steps))
        reference = "the sample period (the median step)"
    deviation = np.abs(steps - period) / period
    if (deviation > tolerance.period).any():
        i = int(np.flatnonzero(deviation > tolerance.period)[0]) + 1
        raise table.error(
            f"time step {float(steps[i - 1])!r} s differs from {reference}, {period!r} s, by the relative "
            f"{deviation[i - 1]:.3g} > {tolerance.period:g}; samples must be uniformly spaced",
            row=i,
            column="t",
        )
    if layout.base is None:
        return None
    base = table.data[:, layout.base]
    unit, deviation = _unit_quaternions(base[:, _QUATERNION])
    if (deviation > tolerance.quaternion).any():
        i = int(np.flatnonzero(deviation > tolerance.quaternion)[0])
        raise table.error(
            f"base quaternion (qx qy qz qw) = {base[i, _QUATERNION].tolist()} has norm "
            f"{1.0 + deviation[i]:.9g}, not 1 within {tolerance.quaternion:g}",
            row=i,
            column="base_qx",
        )
    base[:, _QUATERNION] = unit
    return base


def _limit_violation(
    table: _Table, layout: _Layout, robot: Robot, slack: float
) -> TrajectoryFormatError | None:
    """The first joint value (in time, then column order) outside the model's limits, if any."""
    names = [table.header[j] for j in layout.joints]
    idx_q = [robot.idx_q[robot.joint_names.index(name)] for name in names]
    lower = robot.model.lowerPositionLimit[idx_q]
    upper = robot.model.upperPositionLimit[idx_q]
    q = table.data[:, layout.joints]
    outside = (q < lower - slack) | (q > upper + slack)
    if not outside.any():
        return None
    row, k = (int(i) for i in np.argwhere(outside)[0])
    name, value = names[k], float(q[row, k])
    joint = robot.model.joints[robot.model.getJointId(name)]
    unit = "m" if joint.shortname().startswith(("JointModelP", "JointModelPrismatic")) else "rad"
    side, limit = (
        ("below its lower", float(lower[k])) if value < lower[k] else ("above its upper", float(upper[k]))
    )
    message = f"joint {name!r} = {value!r} {unit} is {side} limit {limit!r} {unit} in {robot.name}"
    count = int(outside.sum())
    if count > 1:
        joints = [names[j] for j in np.flatnonzero(outside.any(axis=0))]
        message += f" ({count} values outside the limits in all, joints {', '.join(joints)})"
    return table.error(message, row=row, column=name)


# --- writing ----------------------------------------------------------------------------------


def _csv_text(trajectory: Trajectory) -> str:
    """The CSV file: format line, metadata, integrity lines (`INTEGRITY_KEYS`), header, rows."""
    header = ["t", *trajectory.joint_names]
    columns = [trajectory.t[:, None], trajectory.q]
    if trajectory.base is not None:
        header += BASE_COLUMNS
        columns.append(trajectory.base)
    for name, values in trajectory.plan.items():
        header.append(name)
        columns.append(values[:, None])
    # repr of a Python float is the shortest string that parses back to the same double
    rows = [",".join(map(repr, row)) for row in np.hstack(columns).tolist()]
    lines = [f"# {_FORMAT_LINE}"]
    lines += [f"# {key}: {value}".rstrip() for key, value in trajectory.metadata.items()]
    lines += [f"# samples: {len(rows)}", f"# sha256: {_checksum(rows)}"]
    lines.append(",".join(header))
    return "\n".join(lines + rows) + "\n"


def _checksum(rows: list[str]) -> str:
    """SHA-256 of the data rows as written, one per line."""
    return hashlib.sha256(("\n".join(rows) + "\n").encode("utf-8")).hexdigest()


def _check_integrity(path: str, metadata: dict[str, str], lines: dict[str, int], rows: list[str]) -> None:
    """A file cut at a row boundary, or edited, disagrees with its ``samples`` or ``sha256`` line."""
    samples = metadata.pop("samples", None)
    checksum = metadata.pop("sha256", None)
    if samples is not None and samples != str(len(rows)):
        raise TrajectoryFormatError(
            path,
            f"the header says {samples} samples but the file has {len(rows)}: it was cut or edited",
            line=lines["samples"],
        )
    if checksum is not None and checksum != _checksum(rows):
        raise TrajectoryFormatError(
            path, "the data rows do not match the header's sha256: the file was changed", line=lines["sha256"]
        )


# --- shared checks ----------------------------------------------------------------------------


def _joint_name_problem(name: object) -> str | None:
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


def _metadata_problem(key: object, value: object) -> str | None:
    if not isinstance(key, str) or not _METADATA_KEY_RE.fullmatch(key):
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


def _robot_mismatch(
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


def _duplicates(names: tuple[str, ...]) -> list[str]:
    return sorted({name for name in names if names.count(name) > 1})


def _frozen_array(
    value: ArrayLike, name: str, *, ndim: int | None = None, shape: tuple[int, ...] | None = None
) -> NDArray[np.float64]:
    """A read-only float64 copy of ``value``, checked for shape and finiteness."""
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeMismatch(f"{name}: expected an array of numbers, got {type(value).__name__}") from exc
    if ndim is not None and array.ndim != ndim:
        raise ShapeMismatch(f"{name}: expected {ndim} dimension(s), got shape {array.shape}")
    if shape is not None and array.shape != shape:
        raise ShapeMismatch(f"{name}: expected shape {shape}, got {array.shape}")
    if not np.isfinite(array).all():
        first = np.argwhere(~np.isfinite(array))[0].tolist()
        raise NonFiniteValue(f"{name}: NaN or Inf at index {first}")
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
