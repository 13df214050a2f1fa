"""The efficacy table of a walking-bar campaign as Markdown, from its summary.json.

    python benchmarks/efficacy_table.py bar-biped17/summary.json [more summary.json ...]

Every level is printed, including those where the compensator does worse: the bar of issue 7
is "wherever open loop falls in >= 20 % of the trials, the compensated walk falls in at most a
tenth as many" and "no level significantly worse (paired exact McNemar test, p < 0.05)".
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
        open_loop = arms[reference]
        for arm, compensated in arms.items():
            if arm != reference:
                rows.append(_row(level, arm, open_loop, compensated))
    return "\n".join(rows)


def _row(level: str, arm: str, open_loop: dict, compensated: dict) -> str:
    rate = open_loop["fall_rate"]
    if compensated["worse"]:
        verdict = "**worse (missed)**"
    elif rate >= 0.2:
        met = compensated["falls"] <= open_loop["falls"] / 10
        verdict = "met (a tenth)" if met else "**missed: not a tenth**"
    else:
        verdict = "met (not worse)"

    def mm(value: float | None) -> str:
        return "—" if value is None else f"{1e3 * value:.0f} mm"

    return (
        f"| {level} | {arm} | {open_loop['falls']}/{open_loop['trials']} | "
        f"{compensated['falls']}/{compensated['trials']} | {compensated['mcnemar_p']:.3g} | {verdict} | "
        f"{mm(open_loop['com_error_median'])} → {mm(compensated['com_error_median'])} | "
        f"{mm(open_loop['zmp_margin_median'])} → {mm(compensated['zmp_margin_median'])} |"
    )


def main(paths: list[str]) -> None:
    for path in paths:
        print(table(json.loads(Path(path).read_text())))
        print()


if __name__ == "__main__":
    main(sys.argv[1:])
