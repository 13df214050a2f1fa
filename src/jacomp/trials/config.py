"""The campaign configuration: a TOML file read into validated dataclasses (docs/trials.md).

Every error is a `jacomp.errors.ConfigError` that names the file and the key and lists the
valid choices, raised before any trial runs.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TypeVar, get_args

from ..compensator import BACKENDS, Backend, default_backend
from ..errors import ConfigError, InvalidParameter, JacompError
from ..models import Robot, builtin_robots
from ..sim.playback import SETTLE_TIME
from ..trajectory.database import open_database
from ..trajectory.footsteps import GaitParameters
from ..walking import FEEDBACKS, Feedback, FeedbackGains, StepAdjustment
from ..walking.estimator import STANCES, Stance
from ._toml import Table
from .levels import DISTURBANCES, ERROR_KEYS, ErrorLevel, parse_errors
from .margins import DEFAULT_ITERATIONS, SEARCHES, Margins

__all__ = [
    "CONTROLLER_KINDS",
    "Campaign",
    "Controller",
    "ControllerKind",
    "Walk",
    "load_campaign",
    "parse_campaign",
]

ControllerKind = Literal["open_loop", "compensated"]
"""A campaign controller: the open-loop playback or the walking compensator."""
CONTROLLER_KINDS: tuple[ControllerKind, ...] = get_args(ControllerKind)
"""Every `ControllerKind`."""
_TOP_KEYS = (
    "name",
    "robot",
    "seed",
    "trials",
    "settle",
    "walk",
    "controllers",
    "common",
    "levels",
    "margins",
)


@dataclass(frozen=True)
class Walk:
    """The walk every trial replays: exactly one of a generated gait, a file, a database entry."""

    gait: GaitParameters | None = None
    file: Path | None = None
    database: str | None = None
    entry: str | None = None


@dataclass(frozen=True)
class Controller:
    """One arm of the campaign: the open-loop replay, or a `jacomp.walking.WalkingCompensator`."""

    name: str
    kind: ControllerKind
    feedback: Feedback | None = None
    """The compensator's feedback law (None: its default)."""
    gains: tuple[tuple[str, float], ...] = ()
    """`FeedbackGains` fields set by the campaign, over the robot description's gains
    (`FeedbackGains.for_robot`); empty: the compensator's default gains."""
    stepping: StepAdjustment | bool | None = None
    """Step adjustment of the compensator (`jacomp.walking.StepAdjustment`; False: none; None:
    the robot description's ``[walking] stepping``)."""
    backend: Backend | None = None
    """Where the compensator's step runs (`jacomp.Compensator`); None for open loop."""
    estimator: Stance = "plan"
    """Where the state estimator takes its stance sole from (`jacomp.walking.StateEstimator`)."""

    def feedback_gains(self, robot: Robot) -> FeedbackGains:
        """The compensator's gains on ``robot``: its description's, then the campaign's."""
        return FeedbackGains.for_robot(robot, **dict(self.gains))


@dataclass(frozen=True)
class Campaign:
    """A validated campaign."""

    name: str
    robot: str
    """A built-in robot name, or the absolute path of a description file."""
    seed: int
    trials: int
    """Trials per level."""
    walk: Walk
    controllers: tuple[Controller, ...]
    levels: tuple[ErrorLevel, ...]
    margins: Margins | None
    source: Path
    """The configuration file."""
    document: Mapping[str, Any]
    """The parsed TOML, as written (what a resumed run compares)."""
    settle: float = SETTLE_TIME
    """Time the servos hold the walk's first configuration before it starts, s
    (`jacomp.sim.playback.play`)."""

    @property
    def reference(self) -> Controller | None:
        """The first open-loop controller: what the others are compared with."""
        return next((c for c in self.controllers if c.kind == "open_loop"), None)

    def controller(self, name: str) -> Controller:
        """The controller named ``name``."""
        return next(c for c in self.controllers if c.name == name)

    def level(self, name: str) -> ErrorLevel:
        """The error level named ``name``."""
        return next(level for level in self.levels if level.name == name)


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate a campaign file."""
    path = Path(path)
    return parse_campaign(path.read_text(), path=path)


def parse_campaign(text: str, *, path: Path) -> Campaign:
    """Validate the campaign ``text``; relative paths in it are relative to ``path``'s folder."""
    where = str(path)
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(where, "", f"not valid TOML: {exc}") from None
    top = Table(document, path=where)
    top.check_keys(_TOP_KEYS)
    folder = path.resolve().parent
    robot = _robot(top, folder)
    controllers = _controllers(top)
    common_table = top.table("common")
    common = ErrorLevel(name="common")
    if common_table is not None:
        common_table.check_keys(ERROR_KEYS)
        common = parse_errors(common_table, name="common")
    levels = _levels(top, common)
    margins = _margins(top, common)
    if not levels and margins is None:
        raise top.error(None, "no [[levels]] and no [margins]: nothing to run")
    return Campaign(
        name=top.text("name", default=path.stem),
        robot=robot,
        seed=top.integer("seed", minimum=0),
        trials=top.integer("trials", minimum=1) if levels else 0,
        walk=_walk(top, folder, robot),
        controllers=controllers,
        levels=levels,
        margins=margins,
        source=path,
        document=document,
        settle=top.number("settle", default=SETTLE_TIME, minimum=0.0),
    )


def _robot(top: Table, folder: Path) -> str:
    name = top.text("robot")
    if name.endswith(".toml"):
        file = (folder / name).resolve()
        if not file.is_file():
            raise top.error("robot", f"no description file {file}")
        return str(file)
    robots = builtin_robots()
    if name not in robots:
        raise top.error("robot", f"unknown robot {name!r}; valid: {', '.join(robots)} or a description .toml")
    return name


def _walk(top: Table, folder: Path, robot: str) -> Walk:
    table = top.table("walk")
    if table is None:
        raise top.error(None, "missing table [walk] (gait = {...}, file = ..., or database + entry)")
    table.check_keys(("gait", "file", "database", "entry"))
    sources = [k for k in ("gait", "file", "database") if k in table]
    if len(sources) != 1:
        raise table.error(
            None, f"give exactly one of gait, file, database (got {', '.join(sources) or 'none'})"
        )
    if "entry" in table and "database" not in table:
        raise table.error("entry", "only with database")
    if (gait := table.table("gait")) is not None:
        fields = [f.name for f in dataclasses.fields(GaitParameters)]
        gait.check_keys(fields)
        try:
            return Walk(gait=GaitParameters(**gait.data))
        except (InvalidParameter, TypeError) as exc:
            raise gait.error(None, str(exc)) from None
    if "file" in table:
        file = (folder / table.text("file")).resolve()
        if not file.is_file():
            raise table.error("file", f"no trajectory file {file}")
        return Walk(file=file)
    name = table.text("database")
    try:
        database = open_database(folder / name if (folder / name).is_dir() else name)
    except JacompError as exc:
        raise table.error("database", str(exc)) from None
    if robot in builtin_robots() and database.robot != robot:
        raise table.error("database", f"its gaits are for {database.robot}, not {robot}")
    return Walk(database=str(database.root), entry=table.text("entry", choices=database.names()))


def _controllers(top: Table) -> tuple[Controller, ...]:
    tables = top.tables("controllers")
    if not tables:
        raise top.error("controllers", "give at least one [[controllers]] (kind = open_loop or compensated)")
    controllers: list[Controller] = []
    for table in tables:
        kind = table.text("kind", choices=CONTROLLER_KINDS)
        table.check_keys(
            ("name", "kind")
            if kind == "open_loop"
            else ("name", "kind", "feedback", "gains", "stepping", "backend", "estimator")
        )
        name = table.text("name")
        if any(c.name == name for c in controllers):
            raise table.error("name", f"controller {name!r} is named twice")
        feedback = None
        stepping: StepAdjustment | bool | None = None
        gains: tuple[tuple[str, float], ...] = ()
        backend: Backend | None = None
        estimator: Stance = "plan"
        if kind == "compensated":
            stepping = _stepping(table)
            feedback = table.text("feedback", default=None, choices=FEEDBACKS)
            gains_table = table.table("gains")
            if gains_table is not None:  # values are checked over the robot's gains (check_campaign):
                gains_table.check_keys([f.name for f in dataclasses.fields(FeedbackGains)])  # a damping
                gains = tuple((key, gains_table.number(key)) for key in gains_table.data)  # needs its K_A
            backend = _backend(table)
            estimator = table.text("estimator", default="plan", choices=STANCES)
        controllers.append(Controller(name, kind, feedback, gains, stepping, backend, estimator))
    return tuple(controllers)


def _stepping(table: Table) -> StepAdjustment | bool | None:
    """The ``stepping`` key of a compensated controller: a table of `StepAdjustment` fields,
    ``false`` for none, ``true`` for the default one, absent for the robot description's."""
    value = table.value("stepping", None)
    if value is None or isinstance(value, bool):
        return value
    if not isinstance(value, dict):
        raise table.error(
            "stepping", f"expected true, false or a table of StepAdjustment fields, got {value!r}"
        )
    return _dataclass_table(table.table("stepping"), StepAdjustment)


def _backend(table: Table) -> Backend:
    """The ``backend`` key of a compensated controller (default: `default_backend`)."""
    backend = table.text("backend", default=default_backend(), choices=BACKENDS)
    if backend == "core" and default_backend() != "core":
        raise table.error(
            "backend",
            "'core' needs the jacomp_core module, which does not import here (install it with "
            "`pip install --no-build-isolation ./cpp`, docs/core.md); valid here: python",
        )
    return backend


_Fields = TypeVar("_Fields", FeedbackGains, StepAdjustment)


def _dataclass_table(table: Table | None, kind: type[_Fields]) -> _Fields | None:
    """A table of numbers as the dataclass ``kind`` (its fields are the valid keys), or None."""
    if table is None:
        return None
    table.check_keys([f.name for f in dataclasses.fields(kind)])
    try:
        return kind(**{k: table.number(k) for k in table.data})
    except InvalidParameter as exc:
        raise table.error(None, str(exc)) from None


def _levels(top: Table, common: ErrorLevel) -> tuple[ErrorLevel, ...]:
    levels: list[ErrorLevel] = []
    for table in top.tables("levels"):
        name = table.text("name")
        table = Table(table.data, path=table.path, key=f"levels[{name}]")
        table.check_keys(("name", *ERROR_KEYS))
        if any(level.name == name for level in levels):
            raise table.error("name", f"level {name!r} is named twice")
        levels.append(parse_errors(table, name=name).merged_over(common))
    return tuple(levels)


def _margins(top: Table, common: ErrorLevel) -> Margins | None:
    table = top.table("margins")
    if table is None:
        return None
    table.check_keys(("disturbance", "range", "seeds", "search", "iterations", "step", "errors"))
    disturbance = table.text("disturbance", choices=DISTURBANCES)
    low, high = table.numbers("range", 2)
    if not 0.0 <= low < high:
        raise table.error("range", f"expected [low, high] with 0 <= low < high, got {[low, high]}")
    search = table.text("search", default="bisection", choices=SEARCHES)
    step = table.number("step", above=0.0) if "step" in table else None
    if step is not None and search != "sweep":
        raise table.error("step", 'the step of search = "sweep"; a bisection halves its bracket')
    errors = table.table("errors") or Table({}, path=table.path, key=table.where("errors"))
    errors.check_keys(ERROR_KEYS)
    return Margins(
        disturbance=disturbance,
        low=low,
        high=high,
        seeds=table.integer("seeds", minimum=1),
        iterations=table.integer("iterations", default=DEFAULT_ITERATIONS, minimum=1),
        errors=parse_errors(errors, name="margins", open_size=disturbance).merged_over(common),
        search=search,
        step=step,
    )
