"""A step database: a folder of precalculated gaits with an index, from which the robot selects
the trajectory for the situation (the paper's Sec. I scheme).

The folder holds ``index.toml`` and one trajectory file per gait::

    robot = "biped17"
    [[gait]]
    name = "forward-4cm"
    file = "forward-4cm.npz"
    steps = 8
    length = 0.04        # m per step
    width = 0.1          # m between the feet
    duration = 0.5       # s per step
    double_support = 0.1 # s
    clearance = 0.03     # m
    turn = 0.0           # rad per step
    description = "straight ahead"
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path

from ..atomic import write_atomic
from ..errors import DatabaseFormatError, GaitNotFound, InvalidParameter
from ..models.robot import Robot
from .files import Trajectory, read_trajectory, write_trajectory
from .footsteps import GaitParameters
from .gait import generate_gait, stance_width

__all__ = [
    "DEFAULT_VARIANTS",
    "GaitEntry",
    "StepDatabase",
    "build_database",
    "builtin_databases",
    "open_database",
]

INDEX = "index.toml"
_SCALES = {"length": 0.05, "width": 0.05, "turn": 0.2, "duration": 0.2, "steps": 10.0}
"""Distances of the selection criteria that count as equally far (m, m, rad, s, steps)."""


@dataclass(frozen=True)
class GaitEntry:
    """One gait of a database."""

    name: str
    file: str
    steps: int
    length: float
    width: float
    duration: float
    double_support: float
    clearance: float
    turn: float
    description: str = ""


@dataclass(frozen=True)
class StepDatabase:
    """A folder of precalculated gaits with its ``index.toml`` (`open_database`)."""

    root: Path
    robot: str
    entries: tuple[GaitEntry, ...]

    def names(self) -> tuple[str, ...]:
        """The gaits' names, in the index's order."""
        return tuple(e.name for e in self.entries)

    def entry(self, name: str) -> GaitEntry:
        """The gait named ``name``; `GaitNotFound` lists the others."""
        for e in self.entries:
            if e.name == name:
                return e
        raise GaitNotFound(name, self.names(), database=str(self.root))

    def select(self, **criteria: float | None) -> GaitEntry:
        """The gait nearest to the criteria (length, width, turn, duration, steps; scaled)."""
        unknown = sorted(set(criteria) - set(_SCALES))
        if unknown:
            raise InvalidParameter(f"unknown selection criteria {unknown}; use {', '.join(_SCALES)}")
        wanted = {k: float(v) for k, v in criteria.items() if v is not None}
        if not wanted:
            raise InvalidParameter(f"give at least one criterion: {', '.join(_SCALES)}")

        def distance(entry: GaitEntry) -> float:
            return math.fsum(((getattr(entry, k) - v) / _SCALES[k]) ** 2 for k, v in wanted.items())

        nearest = min(self.entries, key=distance)
        for key, value in wanted.items():  # nearest is not near: say what the database covers
            if not abs(getattr(nearest, key) - value) <= _SCALES[key]:
                covered = [getattr(e, key) for e in self.entries]
                raise InvalidParameter(
                    f"no gait of {self.root} near {key} = {value:g}: its gaits have {key} "
                    f"{min(covered):g} to {max(covered):g}, and the nearest, {nearest.name}, is "
                    f"{abs(getattr(nearest, key) - value):g} away (more than {_SCALES[key]:g}); "
                    f"generate that gait with 'jacomp gait' instead"
                )
        return nearest

    def load(self, entry: GaitEntry | str, robot: Robot | None = None) -> Trajectory:
        """The gait's trajectory (checked against ``robot`` when given)."""
        entry = self.entry(entry) if isinstance(entry, str) else entry
        return read_trajectory(self.root / entry.file, robot=robot)


def _builtin_root() -> Path:
    return Path(str(resources.files("jacomp.trajectory") / "database"))


def builtin_databases() -> tuple[str, ...]:
    """Robots with a database shipped in the package."""
    root = _builtin_root()
    return tuple(sorted(p.parent.name for p in root.glob(f"*/{INDEX}")))


def open_database(location: str | Path) -> StepDatabase:
    """A database folder, or the name of a built-in one (see `builtin_databases`)."""
    root = Path(location)
    if not (root / INDEX).is_file():
        builtin = _builtin_root() / str(location)
        if not (builtin / INDEX).is_file():
            raise DatabaseFormatError(
                f"{location}: not a step database (no {INDEX}); built-in databases: "
                f"{', '.join(builtin_databases()) or 'none'}"
            )
        root = builtin
    try:
        index = tomllib.loads((root / INDEX).read_text())
        entries = tuple(GaitEntry(**g) for g in index.get("gait", []))
        robot = index["robot"]
    except (tomllib.TOMLDecodeError, TypeError, KeyError) as exc:
        raise DatabaseFormatError(f"{root / INDEX}: malformed index: {exc}") from None
    return StepDatabase(root, robot, entries)


def _toml_value(value: object) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(value)


DEFAULT_VARIANTS: tuple[tuple[str, dict, str], ...] = (
    ("in-place", {"length": 0.0}, "walking in place"),
    ("forward-2cm", {"length": 0.02}, "short steps straight ahead"),
    ("forward-4cm", {"length": 0.04}, "straight ahead"),
    ("forward-6cm", {"length": 0.06}, "long steps straight ahead"),
    ("forward-4cm-wide", {"length": 0.04, "width_offset": 0.02}, "straight ahead, feet 2 cm wider apart"),
    ("turn-left", {"length": 0.02, "turn": math.radians(8)}, "turning left 8° per step"),
)
"""The gaits of a default database: (name, parameters, description); ``width_offset`` widens the stance."""


def build_database(
    robot: Robot,
    root: str | Path,
    *,
    variants: Sequence[tuple[str, dict, str]] = DEFAULT_VARIANTS,
    base: GaitParameters = GaitParameters(steps=8),
    on_progress: Callable[[str, int, int], None] | None = None,
) -> StepDatabase:
    """Generate each variant of ``base`` and write the folder with its index."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    entries = []
    for name, changes, description in variants:
        changes = dict(changes)
        offset = changes.pop("width_offset", 0.0)
        parameters = GaitParameters(**{**asdict(base), **changes})
        if offset:
            parameters = GaitParameters(**{**asdict(parameters), "width": stance_width(robot) + offset})
        progress = (lambda k, n, name=name: on_progress(name, k, n)) if on_progress else None
        gait = generate_gait(robot, parameters, on_progress=progress)
        file = f"{name}.npz"
        write_trajectory(gait.trajectory, root / file)
        p = parameters
        entries.append(
            GaitEntry(
                name,
                file,
                p.steps,
                p.length,
                gait.footplan.width,
                p.duration,
                p.double_support,
                p.clearance,
                p.turn,
                description,
            )
        )
    lines = [f"robot = {_toml_value(robot.name)}", ""]
    for entry in entries:
        lines.append("[[gait]]")
        lines.extend(f"{key} = {_toml_value(value)}" for key, value in asdict(entry).items())
        lines.append("")
    write_atomic(root / INDEX, "\n".join(lines))
    return StepDatabase(root, robot.name, tuple(entries))
