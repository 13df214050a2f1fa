"""A whole campaign: configuration → trials (resumable) → summary.json, figures and report.html.

The output folder remembers its campaign: the configuration is copied into it
(`CONFIG_NAME`) and every finished trial is in `RESULTS_NAME`. A rerun with the same
configuration runs only what is missing (nothing, for a finished campaign); a different
configuration is refused.
"""

from __future__ import annotations

import json
import shlex
import time
import tomllib
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import NamedTuple

from ..atomic import write_atomic
from ..errors import CampaignMismatch, InvalidParameter
from .config import Campaign, load_campaign
from .execution import Progress, SerialExecutor, dask_executor, execute, pending_tasks
from .figures import plot_fall_rates, plot_survival
from .report import write_report
from .results import RecordKey, ResultsFile, TrialRecord
from .runner import check_campaign
from .summary import CampaignSummary, summarise

__all__ = ["CONFIG_NAME", "RESULTS_NAME", "CampaignRun", "run_campaign"]

CONFIG_NAME = "campaign.toml"
"""Name of the copy of the campaign configuration kept in the output folder."""
RESULTS_NAME = "trials.jsonl"
"""Name of the results file in the output folder: one JSON line per trial."""


class CampaignRun(NamedTuple):
    """What a call of `run_campaign` did and wrote."""

    summary: CampaignSummary
    files: dict[str, Path]
    """``config``, ``trials``, ``summary``, ``report`` and the figures by name."""
    ran: int
    """Trials simulated by this call."""
    reused: int
    """Trials read from an earlier run."""
    wall: float
    """Wall-clock time of the trials, s."""


def run_campaign(
    config: str | Path,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    serial: bool = False,
    on_progress: Callable[[Progress], None] | None = None,
) -> CampaignRun:
    """Run (or resume) the campaign of file ``config`` into folder ``out``.

    Default: a Dask `LocalCluster` of ``workers`` single-threaded processes (one per core);
    ``scheduler`` the address of an existing Dask cluster instead; ``serial`` runs every trial
    in this process.
    """
    if serial and (scheduler is not None or workers is not None):
        raise InvalidParameter("serial runs in this process: it takes no scheduler or workers")
    if scheduler is not None and workers is not None:
        raise InvalidParameter("workers sizes the local cluster; an existing cluster (scheduler) has its own")
    if workers is not None and workers < 1:
        raise InvalidParameter(f"workers must be >= 1, got {workers}")
    config, out = Path(config), Path(out)
    campaign = load_campaign(config)
    copy = out / CONFIG_NAME
    _check_same(campaign, copy)
    store = ResultsFile(out / RESULTS_NAME)
    records: dict[RecordKey, TrialRecord] = {}
    for record in store.load():
        records.setdefault(record.key, record)
    _check_settled(campaign, records.values(), store.path)
    reused = len(records)
    start = time.perf_counter()
    pending = bool(pending_tasks(campaign, records))
    if pending:
        check_campaign(campaign)
    if not copy.exists():
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(copy, campaign.source.read_text())
    if pending:
        if serial:
            execute(campaign, store, records, SerialExecutor(campaign), on_progress=on_progress)
        else:
            with dask_executor(campaign, scheduler=scheduler, workers=workers) as executor:
                execute(campaign, store, records, executor, on_progress=on_progress)
    wall = time.perf_counter() - start
    summary = summarise(campaign, records)
    files = {"config": copy, "trials": store.path}
    files["summary"] = write_atomic(out / "summary.json", json.dumps(summary.to_json(), indent=2) + "\n")
    figures = [plot_fall_rates(summary, out / "fall_rates.png")] if campaign.levels else []
    if campaign.margins is not None:
        figures.append(plot_survival(summary, out / "margins_survival.png"))
    files |= {f.stem: f for f in figures}
    command = shlex.join(["jacomp", "trials", str(config), "-o", str(out)])
    files["report"] = write_report(
        summary, out / "report.html", figures=figures, command=command, config_text=copy.read_text()
    )
    return CampaignRun(summary, files, len(records) - reused, reused, wall)


def _check_settled(campaign: Campaign, records: Iterable[TrialRecord], path: Path) -> None:
    """Refuse to mix walks started after different settling times (records written before the
    settling existed started at once: 0 s)."""
    for record in records:
        settle = record.summary.get("settle", 0.0)
        if settle != campaign.settle:
            raise CampaignMismatch(
                f"{path} holds trials whose walks settled {settle:g} s before they started, and "
                f"{campaign.source} settles {campaign.settle:g} s; give settle = {settle:g} there to resume "
                "them, or choose another output folder"
            )


def _check_same(campaign: Campaign, copy: Path) -> None:
    """Refuse to resume into a folder whose configuration copy is another campaign."""
    if not copy.exists():
        return
    theirs = tomllib.loads(copy.read_text())
    if theirs != campaign.document:
        keys = sorted(set(theirs) | set(campaign.document))
        differ = [k for k in keys if theirs.get(k) != campaign.document.get(k)]
        raise CampaignMismatch(
            f"{copy.parent} holds the results of another campaign: {copy} differs from "
            f"{campaign.source} in {', '.join(differ)}; choose another output folder, or delete "
            f"{copy.parent} to start over"
        )
