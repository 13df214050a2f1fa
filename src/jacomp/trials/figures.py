"""Figures of a campaign: fall rates with their intervals, and survival against disturbance size."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..atomic import save_figure
from ..errors import InvalidParameter
from .margins import UNITS, survival
from .summary import CampaignSummary

__all__ = ["plot_fall_rates", "plot_survival"]


def plot_fall_rates(summary: CampaignSummary, path: Path) -> Path:
    """Fall rate per level (groups) and controller (bars), with 95 % Wilson intervals."""
    levels = list(summary.levels)
    controllers = [c.name for c in summary.campaign.controllers]
    fig = Figure(
        figsize=(max(6.0, 0.9 * len(levels) * max(1, len(controllers)) / 2 + 2), 4.2), layout="constrained"
    )
    ax = fig.add_subplot()
    width = 0.8 / len(controllers)
    x = np.arange(len(levels))
    for k, name in enumerate(controllers):
        arms = [summary.levels[level][name] for level in levels]
        rate = np.array([100 * a.fall_rate if a.trials else np.nan for a in arms])
        low = np.array([100 * a.fall_rate_ci95.low if a.trials else np.nan for a in arms])
        high = np.array([100 * a.fall_rate_ci95.high if a.trials else np.nan for a in arms])
        offset = (k - (len(controllers) - 1) / 2) * width
        ax.bar(x + offset, rate, width, label=name)
        ax.errorbar(x + offset, rate, yerr=[rate - low, high - rate], fmt="none", ecolor="k", capsize=3, lw=1)
    ax.set_xticks(x, levels, rotation=30, ha="right")
    ax.set_ylabel("falls [%] (95 % Wilson interval)")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=8)
    trials = summary.campaign.trials
    ax.set_title(f"{summary.campaign.name}: fall rate per level ({trials} paired trials)", fontsize=10)
    return save_figure(fig, path)


def plot_survival(summary: CampaignSummary, path: Path) -> Path:
    """Fraction of the seeds that survive each disturbance size, per controller (margins runs)."""
    margins = summary.campaign.margins
    if margins is None:
        raise InvalidParameter(f"campaign {summary.campaign.name!r} has no [margins]: no survival to plot")
    sizes = np.linspace(margins.low, margins.high, 200)
    fig = Figure(figsize=(6.5, 4.0), layout="constrained")
    ax = fig.add_subplot()
    for name, result in summary.margins.items():
        if result.margins:
            ax.plot(sizes, 100 * np.array(survival(result.margins, sizes)), label=name)
    ax.set_xlabel(f"{margins.disturbance} ({UNITS[margins.disturbance]})")
    ax.set_ylabel("seeds that stay up [%]")
    ax.set_ylim(-3, 103)
    ax.legend(fontsize=8)
    ax.set_title(
        f"{summary.campaign.name}: survival against {margins.disturbance} size ({margins.seeds} seeds, "
        f"{margins.search})",
        fontsize=10,
    )
    return save_figure(fig, path)
