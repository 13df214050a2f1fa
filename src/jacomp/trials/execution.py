"""Running a campaign's trials, in this process or on a Dask cluster, and keeping every result.

`execute` submits what the results file lacks (the trials, then each margin search one step
at a time), appends each record as it arrives and reports progress. The executors differ only
in where `jacomp.trials.runner.run_trial` runs: `SerialExecutor` here, `DaskExecutor` on the
workers of a `distributed.LocalCluster` (one single-threaded worker process per core) or of
an existing cluster. The records are the same either way: each depends only on its task.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
from collections import deque
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from types import MappingProxyType
from typing import TYPE_CHECKING, NamedTuple, Protocol

from .config import Campaign
from .margins import Margins
from .results import RecordKey, ResultsFile, TrialRecord, TrialTask
from .runner import run_trial

if TYPE_CHECKING:
    from distributed import Client

__all__ = [
    "DaskExecutor",
    "Executor",
    "Progress",
    "SerialExecutor",
    "cores",
    "dask_executor",
    "execute",
    "margin_falls",
    "pending_tasks",
    "trial_tasks",
]


class Progress(NamedTuple):
    """Where a campaign stands."""

    done: int
    total: int
    """Trials to run in all (margin searches count their most steps until they end)."""
    falls: Mapping[str, tuple[int, int]]
    """Per controller: (falls, trials) over the levels' trials so far (empty without levels)."""
    margins: Mapping[str, tuple[int, int]] = MappingProxyType({})
    """Per controller: (searches finished, seeds) of the margins (empty without margins)."""


class Executor(Protocol):
    """Runs trial tasks: `SerialExecutor` in this process, `DaskExecutor` on a cluster."""

    def submit(self, task: TrialTask) -> None:
        """Queue ``task``; its record comes out of `completed`."""

    def completed(self) -> Iterator[TrialRecord]:
        """Records as tasks finish, including tasks submitted meanwhile; ends when none is left."""
        ...


def cores() -> int:
    """Cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def trial_tasks(campaign: Campaign) -> list[TrialTask]:
    """Every trial of the levels, trial by trial (so that running fall rates stay comparable)."""
    return [
        TrialTask("trial", level.name, i, c.name)
        for i in range(campaign.trials)
        for level in campaign.levels
        for c in campaign.controllers
    ]


def margin_falls(
    campaign: Campaign, records: Mapping[RecordKey, TrialRecord]
) -> dict[tuple[int, str], list[bool]]:
    """Outcomes of each margin search so far, ``[(seed, controller)]`` → falls in step order."""
    if campaign.margins is None:
        return {}
    chains: dict[tuple[int, str], list[bool]] = {
        (seed, c.name): [] for seed in range(campaign.margins.seeds) for c in campaign.controllers
    }
    steps = sorted((r for r in records.values() if r.task.kind == "margin"), key=lambda r: r.task.iteration)
    for record in steps:
        chains[(record.task.trial, record.task.controller)].append(record.fell)
    return chains


def _margin_task(margins: Margins, seed: int, controller: str, falls: list[bool]) -> TrialTask | None:
    size = margins.advance(falls).next_size
    if size is None:
        return None
    return TrialTask("margin", margins.disturbance, seed, controller, len(falls), size)


def pending_tasks(campaign: Campaign, records: Mapping[RecordKey, TrialRecord]) -> list[TrialTask]:
    """What can run now: the missing trials and the next step of every unfinished margin search."""
    tasks = [t for t in trial_tasks(campaign) if t.key not in records]
    if campaign.margins is not None:
        for (seed, controller), falls in margin_falls(campaign, records).items():
            task = _margin_task(campaign.margins, seed, controller, falls)
            if task is not None:
                tasks.append(task)
    return tasks


class _Tally:
    def __init__(self, campaign: Campaign, records: Mapping[RecordKey, TrialRecord]) -> None:
        self.margins = campaign.margins
        self.done = 0
        self.falls = {c.name: [0, 0] for c in campaign.controllers}
        self.trials_total = len(trial_tasks(campaign))
        chains = margin_falls(campaign, records)
        self.margin_budget = dict.fromkeys(chains, campaign.margins.evaluations if campaign.margins else 0)
        self.finished: set[tuple[int, str]] = set()
        for (seed, controller), falls in chains.items():
            self._chain(seed, controller, falls)
        for record in records.values():
            self._count(record)

    def _chain(self, seed: int, controller: str, falls: list[bool]) -> None:
        if self.margins is not None and self.margins.advance(falls).next_size is None:
            self.margin_budget[(seed, controller)] = len(falls)
            self.finished.add((seed, controller))

    def _count(self, record: TrialRecord) -> None:
        self.done += 1
        if record.task.kind == "trial":
            tally = self.falls[record.task.controller]
            tally[0] += record.fell
            tally[1] += 1

    def add(self, record: TrialRecord, chain: list[bool] | None) -> None:
        self._count(record)
        if chain is not None:
            self._chain(record.task.trial, record.task.controller, chain)

    def progress(self) -> Progress:
        total = self.trials_total + sum(self.margin_budget.values())
        falls = {k: (v[0], v[1]) for k, v in self.falls.items()} if self.trials_total else {}
        margins = {}
        if self.margins is not None:
            seeds = self.margins.seeds
            margins = {name: (sum(c == name for _, c in self.finished), seeds) for name in self.falls}
        return Progress(self.done, total, falls, margins)


def execute(
    campaign: Campaign,
    store: ResultsFile,
    records: dict[RecordKey, TrialRecord],
    executor: Executor,
    *,
    on_progress: Callable[[Progress], None] | None = None,
) -> dict[RecordKey, TrialRecord]:
    """Run what ``records`` (read from ``store``) lack; each new record is appended at once."""
    tally = _Tally(campaign, records)
    chains = margin_falls(campaign, records)
    for task in pending_tasks(campaign, records):
        executor.submit(task)
    if on_progress is not None:
        on_progress(tally.progress())
    for record in executor.completed():
        store.append(record)
        records[record.key] = record
        chain = None
        if record.task.kind == "margin" and campaign.margins is not None:
            chain = chains[(record.task.trial, record.task.controller)]
            chain.append(record.fell)
            step = _margin_task(campaign.margins, record.task.trial, record.task.controller, chain)
            if step is not None:
                executor.submit(step)
        tally.add(record, chain)
        if on_progress is not None:
            on_progress(tally.progress())
    return records


class SerialExecutor:
    """Runs the tasks one after the other in this process, in submission order."""

    def __init__(self, campaign: Campaign) -> None:
        self.campaign = campaign
        self._queue: deque[TrialTask] = deque()

    def submit(self, task: TrialTask) -> None:
        """Queue ``task``; its record comes out of `completed`."""
        self._queue.append(task)

    def completed(self) -> Iterator[TrialRecord]:
        """Records as tasks finish, including tasks submitted meanwhile; ends when none is left."""
        while self._queue:
            yield run_trial(self.campaign, self._queue.popleft())


class DaskExecutor:
    """Runs the tasks on a Dask cluster through ``client``, as many at once as it has threads."""

    def __init__(self, campaign: Campaign, client: Client) -> None:
        from distributed import as_completed

        self.client = client
        self._campaign = client.scatter(campaign, broadcast=True)
        self._running = as_completed()

    def submit(self, task: TrialTask) -> None:
        """Queue ``task``; its record comes out of `completed`."""
        self._running.add(self.client.submit(run_trial, self._campaign, task, pure=False))

    def completed(self) -> Iterator[TrialRecord]:
        """Records as tasks finish, including tasks submitted meanwhile; ends when none is left."""
        for future in self._running:
            yield future.result()


@contextmanager
def dask_executor(
    campaign: Campaign, *, scheduler: str | None = None, workers: int | None = None
) -> Iterator[DaskExecutor]:
    """A `DaskExecutor` on the cluster at ``scheduler``, or on a new `distributed.LocalCluster` of
    ``workers`` single-threaded worker processes (default: one per core)."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler) as client:
            yield DaskExecutor(campaign, client)
        return
    with _workers_ignore_interrupts():
        cluster = LocalCluster(
            n_workers=workers or cores(),
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # a free port: another cluster may hold 8787
            silence_logs=logging.ERROR,
        )
    with cluster, Client(cluster) as client:
        yield DaskExecutor(campaign, client)


@contextmanager
def _workers_ignore_interrupts() -> Iterator[None]:
    """Ctrl-C reaches every process of the terminal's group: let only this one handle it (the
    worker processes inherit an ignored SIGINT and are shut down with the cluster)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
