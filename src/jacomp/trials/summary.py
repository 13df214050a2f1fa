"""The campaign's figures per level and controller, and the margins: what summary.json holds."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

from .config import Campaign
from .execution import margin_falls
from .margins import UNITS, MarginSummary, summarise_margins
from .results import RecordKey, TrialRecord
from .statistics import SIGNIFICANCE, ArmSummary, summarise_arm

__all__ = ["CampaignSummary", "summarise"]


@dataclass(frozen=True)
class CampaignSummary:
    """Per level and controller an `ArmSummary`; per controller the margins (if any)."""

    campaign: Campaign
    levels: dict[str, dict[str, ArmSummary]]
    margins: dict[str, MarginSummary]

    def to_json(self) -> dict[str, object]:
        """JSON-ready (non-finite numbers become None)."""
        c = self.campaign
        document: dict[str, object] = {
            "campaign": {
                "name": c.name,
                "robot": c.robot,
                "seed": c.seed,
                "trials_per_level": c.trials,
                "settle": c.settle,
                "controllers": [controller.name for controller in c.controllers],
                "reference": c.reference.name if c.reference else None,
                "significance": SIGNIFICANCE,
            },
            "levels": {
                level: {name: _clean(dataclasses.asdict(arm)) for name, arm in arms.items()}
                for level, arms in self.levels.items()
            },
        }
        if c.margins is not None:
            m = c.margins
            document["margins"] = {
                "disturbance": m.disturbance,
                "unit": UNITS[m.disturbance],
                "range": [m.low, m.high],
                "iterations": m.iterations,
                "search": m.describe(),
                "seeds": m.seeds,
                "controllers": {name: _clean(s._asdict()) for name, s in self.margins.items()},
            }
        return document


def summarise(campaign: Campaign, records: Mapping[RecordKey, TrialRecord]) -> CampaignSummary:
    """Statistics of the records of ``campaign`` (unfinished parts are left out)."""
    by_arm: dict[tuple[str, str], list[TrialRecord]] = {}
    for record in records.values():
        if record.task.kind == "trial":
            by_arm.setdefault((record.task.level, record.task.controller), []).append(record)
    for arm in by_arm.values():
        arm.sort(key=lambda r: r.task.trial)
    reference = campaign.reference.name if campaign.reference else None
    levels = {}
    for level in campaign.levels:
        base = by_arm.get((level.name, reference)) if reference is not None else None
        levels[level.name] = {
            c.name: summarise_arm(by_arm.get((level.name, c.name), []), None if c.name == reference else base)
            for c in campaign.controllers
        }
    margins: dict[str, MarginSummary] = {}
    if campaign.margins is not None:
        results: dict[str, dict[int, float]] = {c.name: {} for c in campaign.controllers}
        for (seed, controller), falls in margin_falls(campaign, records).items():
            margin = campaign.margins.advance(falls).margin
            if margin is not None:
                results[controller][seed] = margin
        margins = summarise_margins(results, reference=reference)
    return CampaignSummary(campaign, levels, margins)


def _clean(value: object) -> object:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value
