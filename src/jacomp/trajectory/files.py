"""Trajectory files: CSV and NPZ reading and writing of `jacomp.trajectory.model.Trajectory`.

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
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Literal, NamedTuple, get_args

import numpy as np
from numpy.typing import NDArray

from ..atomic import write_atomic, write_atomic_bytes
from ..errors import InvalidParameter, JacompError, TrajectoryFormatError
from ..models.robot import Robot
from .model import (
    BASE_COLUMNS,
    INTEGRITY_KEYS,
    METADATA_KEYS,
    PLAN_NAME_RE,
    PLAN_PREFIX,
    Fail,
    Samples,
    Tolerance,
    Trajectory,
    joint_name_problem,
    metadata_problem,
    robot_mismatch,
    validate,
)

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

LimitPolicy = Literal["error", "warn", "ignore"]
"""What `read_trajectory` does with joint values outside the model's position limits."""

_FORMAT_LINE = f"jacomp trajectory v{FORMAT_VERSION}"
_FORMAT_RE = re.compile(r"jacomp trajectory v(\S+)")
_METADATA_RE = re.compile(r"([A-Za-z_][A-Za-z0-9_.\-]*)\s*:\s*(.*)")


class JointLimitWarning(UserWarning):
    """A trajectory read with ``limits="warn"`` has joint values outside the model's limits."""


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
    read = _read_csv if kind == "csv" else _read_npz
    samples, fail = read(path, robot, tolerance)
    _check_plan_codes(samples, fail)
    if robot is not None and limits != "ignore":
        violation = _limit_violation(samples, robot, tolerance.limit, fail)
        if violation is not None and limits == "error":
            raise violation
        gross = _limit_violation(samples, robot, GROSS_LIMIT_EXCESS, fail) if violation else None
        if gross is not None:  # not a joint slightly out, but wrong data: refused even with "warn"
            raise gross
        if violation is not None:
            warnings.warn(str(violation), JointLimitWarning, stacklevel=2)
    trajectory = Trajectory(**samples._asdict())  # validated already: the checks find nothing
    return trajectory if robot is None else trajectory.for_robot(robot)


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


ErrorAt = Callable[..., TrajectoryFormatError]
"""An error at the header of the file being read: ``fail(message, column=...)``."""


def _csv_fail(path: str, lines: list[int], header_line: int) -> Fail:
    """A `TrajectoryFormatError` at the line of a sample (or at the header) of a CSV file."""

    def fail(cls: type[JacompError], message: str, sample: int | None, column: str | None) -> JacompError:
        line = header_line if sample is None else lines[sample]
        return TrajectoryFormatError(path, message, line=line, column=column)

    return fail


def _npz_fail(path: str) -> Fail:
    """A `TrajectoryFormatError` naming the sample (an NPZ file has no lines)."""

    def fail(cls: type[JacompError], message: str, sample: int | None, column: str | None) -> JacompError:
        where = "" if sample is None else f"sample {sample}: "
        return TrajectoryFormatError(path, where + message, column=column)

    return fail


def _file_kind(path: Path) -> Literal["csv", "npz"]:
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return "csv"
    if suffix == ".npz":
        return "npz"
    raise TrajectoryFormatError(
        str(path), f"unsupported file type {path.suffix or '(no suffix)'!r}; use .csv or .npz"
    )


def _read_csv(path: Path, robot: Robot | None, tolerance: Tolerance) -> tuple[Samples, Fail]:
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
    fail = _csv_fail(name, lines, header_line)
    if not rows:
        raise fail(TrajectoryFormatError, "no samples after the header", None, None)
    samples = validate(
        t=data[:, 0],
        joint_names=[header[j] for j in layout.joints],
        q=data[:, layout.joints],
        base=None if layout.base is None else data[:, layout.base],
        plan={header[j]: data[:, j] for j in layout.plan},
        metadata=metadata,
        fail=fail,
        quaternion_tolerance=tolerance.quaternion,
        check_time=lambda t: _check_period(t, metadata, metadata_lines.get("period"), tolerance, fail),
    )
    return samples, fail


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
    if key not in INTEGRITY_KEYS and (problem := metadata_problem(key, value)) is not None:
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


CODED_PLAN_COLUMNS = ("plan_support", "plan_left_contact", "plan_right_contact")
"""Plan columns with codes 0 and 1 (docs/trajectory-format.md)."""

GROSS_LIMIT_EXCESS = math.pi
"""How far (rad, m) beyond a joint's limit a value is refused even with ``limits="warn"``: half a
turn past a stop is wrong data (1e300 rad would reach the simulator), not a trajectory that
touches a limit."""

MAX_NPZ_VALUES = 100_000_000
"""Most numbers an NPZ array may declare (800 MB of float64): an .npy header is read before its
data, so a corrupted shape is refused instead of allocated."""


def _check_plan_codes(samples: Samples, fail: Fail) -> None:
    """The plan columns of `jacomp gait` whose codes docs/trajectory-format.md defines hold them:
    ``plan_support`` 0 (left) or 1 (right), ``plan_<side>_contact`` 0 (swinging) or 1 (in
    contact). Other plan columns are the planner's own data."""
    for name in CODED_PLAN_COLUMNS:
        values = samples.plan.get(name)
        if values is None:
            continue
        bad = ~np.isin(values, (0.0, 1.0))
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            codes = "0 (left) or 1 (right)" if name.endswith("_support") else "0 (swinging) or 1 (in contact)"
            raise fail(InvalidParameter, f"{name} = {values[row]!r}: expected {codes}", row, name)


def _check_npz_sizes(path: Path, name: str) -> None:
    """Refuse an array whose .npy header declares more than `MAX_NPZ_VALUES` numbers."""
    shapes: dict[str, tuple[int, ...]] = {}
    try:
        with zipfile.ZipFile(path) as archive:
            for member in archive.namelist():
                if not member.endswith(".npy"):
                    continue
                with archive.open(member) as handle:
                    version = np.lib.format.read_magic(handle)
                    read = (
                        np.lib.format.read_array_header_1_0
                        if version == (1, 0)
                        else np.lib.format.read_array_header_2_0
                    )
                    shapes[member[:-4]] = read(handle)[0]
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        pass  # np.load names what is wrong with the archive
    for key, shape in shapes.items():
        size = math.prod(shape)
        if size > MAX_NPZ_VALUES:
            raise TrajectoryFormatError(
                name,
                f"the array {key!r} declares shape {shape}, {size:.3g} values, more than "
                f"{MAX_NPZ_VALUES:.0e}: a corrupted header or not a trajectory",
                column=key,
            )


def _read_npz(path: Path, robot: Robot | None, tolerance: Tolerance) -> tuple[Samples, Fail]:
    name = str(path)
    if not zipfile.is_zipfile(path):
        raise TrajectoryFormatError(
            name, "cannot read the file as NPZ: it is not a zip archive of .npy arrays"
        )
    _check_npz_sizes(path, name)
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
    npz_fail = _npz_fail(name)

    def fail(message: str, *, column: str | None = None) -> JacompError:
        return npz_fail(TrajectoryFormatError, message, None, column)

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
    joint_names = arrays["joint_names"]
    if joint_names.dtype.kind != "U" or joint_names.ndim != 1:
        raise fail(
            f"expected a 1-D array of strings, got {joint_names.dtype} of shape {joint_names.shape}",
            column="joint_names",
        )
    numeric = [key for key in arrays if key not in ("format", "joint_names", "metadata")]
    for key in numeric:
        if arrays[key].dtype.kind not in "iuf":
            raise fail(f"expected real numbers, got dtype {arrays[key].dtype}", column=key)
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
            metadata[key] = value
    samples = validate(
        t=arrays["t"],
        joint_names=[str(n) for n in joint_names],
        q=arrays["q"],
        base=arrays.get("base"),
        plan={key: values for key, values in arrays.items() if key.startswith(PLAN_PREFIX)},
        metadata=metadata,
        fail=npz_fail,
        quaternion_tolerance=tolerance.quaternion,
        check_time=lambda t: _check_period(t, metadata, None, tolerance, npz_fail),
    )
    if robot is not None:
        mismatch = robot_mismatch(robot, samples.joint_names, has_base=samples.base is not None)
        if mismatch is not None:
            raise fail(mismatch[0], column=mismatch[1])
    return samples, npz_fail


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
            if not PLAN_NAME_RE.fullmatch(name):
                raise fail(f"a plan column name is {PLAN_PREFIX!r} then letters, digits, _ . -", column=name)
            plan.append(j)
        elif name not in BASE_COLUMNS:
            if (problem := joint_name_problem(name)) is not None:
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
        mismatch = robot_mismatch(robot, [header[j] for j in joints], has_base=bool(present))
        if mismatch is not None:
            raise fail(mismatch[0], column=mismatch[1])
    base = [seen[name] for name in BASE_COLUMNS] if present else None
    return _Layout(joints, base, plan)


def _check_period(
    t: NDArray[np.float64], metadata: dict[str, str], line: int | None, tolerance: Tolerance, fail: Fail
) -> None:
    """Uniform sampling: every step within `Tolerance.T` of the stated or the median period."""
    steps = np.diff(t)
    if "period" in metadata:
        period = float(metadata["period"])
        reference = "the stated period" + (f" (line {line})" if line is not None else " (metadata)")
    else:
        period = float(np.median(steps))
        reference = "the sample period (the median step)"
    deviation = np.abs(steps - period) / period
    if (deviation > tolerance.T).any():
        i = int(np.flatnonzero(deviation > tolerance.T)[0]) + 1
        raise fail(
            InvalidParameter,
            f"time step {float(steps[i - 1])!r} s differs from {reference}, {period!r} s, by the relative "
            f"{deviation[i - 1]:.3g} > {tolerance.T:g}; samples must be uniformly spaced",
            i,
            "t",
        )


def _limit_violation(samples: Samples, robot: Robot, slack: float, fail: Fail) -> JacompError | None:
    """The first joint value (in time, then column order) outside the model's limits, if any."""
    names = samples.joint_names
    idx_q = [robot.idx_q[robot.joint_names.index(name)] for name in names]
    lower = robot.model.lowerPositionLimit[idx_q]
    upper = robot.model.upperPositionLimit[idx_q]
    q = samples.q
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
    return fail(TrajectoryFormatError, message, row, name)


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
