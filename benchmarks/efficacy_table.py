"""The efficacy table of a walking-bar campaign as Markdown, from its summary.json.

    python benchmarks/efficacy_table.py bar-biped17/summary.json [more summary.json ...]

Every level is printed, including those where the compensator does worse: the bar of issue 7
is "wherever open loop falls in >= 20 % of the trials, the compensated walk falls in at most a
tenth as many" and "no level significantly worse (paired exact McNemar test, p < 0.05)".
A campaign with [margins] also gets their table: per controller the median margin over the
seeds and the median ratio to open loop; for pushes, against issue 12's bar (the median largest
push survived at least twice open loop's and at least 0.23 m/s).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def table(summary: dict) -> str:
    """One row per level and compensated arm, each against the campaign's reference (open loop)."""
    campaign = summary["campaign"]
    name = campaign.get("name", "") if isinstance(campaign, dict) else str(campaign)
    reference = campaign.get("reference", "open-loop") if isinstance(campaign, dict) else "open-loop"
    reference = reference or "open-loop"  # a campaign without open loop: its columns read "—"
    rows = [
        f"**{name}**",
        "",
        "| level | controller | open loop falls | compensated falls | McNemar p | verdict "
        "| CoM error, median | worst ZMP margin, median |",
        "|---|---|---|---|---|---|---|---|",
    ]
    levels = summary["levels"]
    items = levels.items() if isinstance(levels, dict) else levels
    for level, arms in items:
        open_loop = arms.get(reference)
        for arm, compensated in arms.items():
            if arm != reference:
                rows.append(_row(level, arm, open_loop, compensated))
    return "\n".join(rows)


def _row(level: str, arm: str, open_loop: dict | None, compensated: dict) -> str:
    def mm(value: float | None) -> str:
        return "—" if value is None else f"{1e3 * value:.0f} mm"

    if open_loop is None:
        return (
            f"| {level} | {arm} | — | {compensated['falls']}/{compensated['trials']} | — "
            f"| — (no open loop) | {mm(compensated['com_error_median'])} "
            f"| {mm(compensated['zmp_margin_median'])} |"
        )
    rate = open_loop["fall_rate"]
    if compensated["worse"]:
        verdict = "**worse (missed)**"
    elif rate >= 0.2:
        met = compensated["falls"] <= open_loop["falls"] / 10
        verdict = "met (a tenth)" if met else "**missed: not a tenth**"
    else:
        verdict = "met (not worse)"
    return (
        f"| {level} | {arm} | {open_loop['falls']}/{open_loop['trials']} | "
        f"{compensated['falls']}/{compensated['trials']} | {compensated['mcnemar_p']:.3g} | {verdict} | "
        f"{mm(open_loop['com_error_median'])} → {mm(compensated['com_error_median'])} | "
        f"{mm(open_loop['zmp_margin_median'])} → {mm(compensated['zmp_margin_median'])} |"
    )


PUSH_BAR = 0.23
"""Issue 12: the median largest push survived, Δv in m/s, at least this (and 2x open loop's)."""


def margins_table(summary: dict) -> str:
    """One row per controller: its margins over the seeds, against the reference's."""
    margins = summary["margins"]
    controllers = margins["controllers"]
    campaign = summary["campaign"]
    reference = campaign.get("reference", "open-loop") if isinstance(campaign, dict) else "open-loop"
    base = controllers.get(reference, {}).get("median")
    low, high = margins["range"]
    search = margins.get("search", f"bisection on [{low:g}, {high:g}] ({margins['iterations']} halvings)")
    rows = [
        f"margins: {margins['disturbance']} ({margins['unit']}) by {search}",
        "",
        "| controller | seeds | median margin | median ratio to open loop | verdict |",
        "|---|---|---|---|---|",
    ]
    for name, arm in controllers.items():
        median, ratio = arm["median"], arm["ratio_median"]
        verdict = ""
        if margins["disturbance"] == "push" and name != reference and median is not None:
            met = median >= PUSH_BAR and base is not None and median >= 2 * base
            verdict = "met (medians)" if met else f"**missed** (needs ≥ {max(PUSH_BAR, 2 * (base or 0)):.2f})"
        shown = "—" if median is None else f"{median:.3g}"
        ratio_shown = "—" if ratio is None else f"{ratio:.2f} ({arm['ratio_seeds']} seeds)"
        rows.append(f"| {name} | {len(arm['margins'])} | {shown} | {ratio_shown} | {verdict} |")
    return "\n".join(rows)


def main(paths: list[str]) -> None:
    for path in paths:
        summary = json.loads(Path(path).read_text())
        if summary["levels"]:
            print(table(summary))
            print()
        if summary.get("margins"):
            print(margins_table(summary))
            print()


if __name__ == "__main__":
    main(sys.argv[1:])
