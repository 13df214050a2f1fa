"""Trial results: one record per finished trial, appended at once to a JSON-lines file.

The file is the campaign's memory: a rerun reads it and runs only the trials it lacks. A run
killed while writing may leave a partial last line; it is dropped (and the file rewritten
without it) when the file is read again.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, NamedTuple

from ..atomic import write_atomic
from ..errors import ResultsFormatError

__all__ = ["RecordKey", "ResultsFile", "TrialKind", "TrialRecord", "TrialTask", "encode"]

TrialKind = Literal["trial", "margin"]
"""A trial drawn for a level, or one run of a robustness margin's bisection."""
RecordKey = tuple[str, str, int, str, int]
"""(kind, level, trial, controller, iteration): what identifies a record in the results file."""


class TrialTask(NamedTuple):
    """One simulation to run: a trial of a level, or one step of a margin bisection."""

    kind: TrialKind
    level: str
    """The level's name (for a margin, its disturbance)."""
    trial: int
    """Trial index within the level (for a margin, the seed index)."""
    controller: str
    iteration: int = -1
    """Step of a margin's search (-1 for a trial)."""
    size: float | None = None
    """Disturbance size tried by a margin step."""

    @property
    def key(self) -> RecordKey:
        """The task's `RecordKey`."""
        return (self.kind, self.level, self.trial, self.controller, self.iteration)


@dataclass(frozen=True)
class TrialRecord:
    """A finished trial: what ran, what was drawn, and the playback summary."""

    task: TrialTask
    parameters: Mapping[str, object] = field(default_factory=dict)
    """The drawn plant errors (`jacomp.trials.levels.PlantDraw.parameters`)."""
    summary: Mapping[str, object] = field(default_factory=dict)
    """`jacomp.sim.playback.Playback.summary` without the timing (so that reruns compare equal)."""
    error: str | None = None
    """A jacomp error raised inside the playback (the controller gave up: counted as a fall)."""

    @property
    def key(self) -> RecordKey:
        """The task's `RecordKey`."""
        return self.task.key

    @property
    def fell(self) -> bool:
        """True when the robot fell or the run failed."""
        return self.error is not None or bool(self.summary.get("fell"))

    def to_json(self) -> dict[str, object]:
        """The record as one line of the results file."""
        task = self.task
        line: dict[str, object] = {"kind": task.kind, "level": task.level, "trial": task.trial}
        line["controller"] = task.controller
        if task.kind == "margin":
            line |= {"iteration": task.iteration, "size": task.size}
        line |= {"parameters": self.parameters, "summary": self.summary}
        if self.error is not None:
            line["error"] = self.error
        return line

    @classmethod
    def from_json(cls, line: dict) -> TrialRecord:
        """The record of one line of the results file (the inverse of `to_json`)."""
        task = TrialTask(
            line["kind"],
            line["level"],
            int(line["trial"]),
            line["controller"],
            int(line.get("iteration", -1)),
            line.get("size"),
        )
        return cls(task, line["parameters"], line["summary"], line.get("error"))


def encode(record: TrialRecord) -> str:
    """One line of the results file (sorted keys: equal records give equal lines)."""
    return json.dumps(record.to_json(), sort_keys=True, allow_nan=False) + "\n"


class ResultsFile:
    """The JSON-lines results of a campaign (``trials.jsonl``)."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def load(self) -> list[TrialRecord]:
        """The records in the file; a partial last line is dropped from the file."""
        if not self.path.exists():
            return []
        text = self.path.read_text()
        lines = text.splitlines(keepends=True)
        records = []
        for number, line in enumerate(lines, start=1):
            last = number == len(lines)
            try:
                if not line.endswith("\n"):
                    raise ValueError("no end of line")
                records.append(TrialRecord.from_json(json.loads(line)))
            except (ValueError, KeyError, TypeError) as exc:
                if not last:
                    raise ResultsFormatError(str(self.path), number, f"not a trial record: {exc}") from None
                write_atomic(self.path, "".join(lines[:-1]))  # a run killed while writing
        return records

    def append(self, record: TrialRecord) -> None:
        """Add one record, on disk when this returns."""
        with self.path.open("a") as stream:
            stream.write(encode(record))
            stream.flush()
            os.fsync(stream.fileno())
