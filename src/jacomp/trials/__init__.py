"""Robustness trials: paired Monte Carlo campaigns of seeded plant errors, on Dask.

`run_campaign` reads a TOML campaign (docs/trials.md), runs every trial of every level for
every controller (trial i of a level is the same plant for every controller), keeps each
result as it arrives, and writes summary.json, the figures and report.html.
"""

from .campaign import CONFIG_NAME, RESULTS_NAME, CampaignRun, run_campaign
from .config import Campaign, Controller, Walk, load_campaign, parse_campaign
from .levels import ErrorLevel, PlantDraw, draw_plant
from .margins import Margins
from .results import ResultsFile, TrialRecord, TrialTask
from .runner import run_trial
from .statistics import ArmSummary, mcnemar_exact, wilson_interval
from .summary import CampaignSummary

__all__ = [
    "CONFIG_NAME",
    "RESULTS_NAME",
    "ArmSummary",
    "Campaign",
    "CampaignRun",
    "CampaignSummary",
    "Controller",
    "ErrorLevel",
    "Margins",
    "PlantDraw",
    "ResultsFile",
    "TrialRecord",
    "TrialTask",
    "Walk",
    "draw_plant",
    "load_campaign",
    "mcnemar_exact",
    "parse_campaign",
    "run_campaign",
    "run_trial",
    "wilson_interval",
]
