"""The campaign's report: the table as text (for the terminal) and a self-contained report.html.

Every level is reported, also where compensation does worse (those rows are marked).
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path

from ..atomic import write_atomic
from .margins import UNITS
from .statistics import SIGNIFICANCE, ArmSummary
from .summary import CampaignSummary

__all__ = ["table_rows", "text_table", "write_report"]

_HEADER = (
    "level",
    "controller",
    "falls",
    "fall rate",
    "95 % CI",
    "p (McNemar)",
    "bar",
    "CoM err med",
    "CoM err max",
    "ZMP margin med",
    "ZMP margin min",
    "fall time med",
)


def _mm(value: float | None) -> str:
    return "—" if value is None else f"{round(value * 1e3, 1) + 0.0:.1f} mm"  # + 0.0: no "-0.0"


def _row(level: str, name: str, arm: ArmSummary) -> list[str]:
    if not arm.trials:
        return [level, name, "0/0", *["—"] * (len(_HEADER) - 3)]
    p = "—" if arm.mcnemar_p is None else f"{arm.mcnemar_p:.3g}"
    if arm.worse:
        p += " (worse)"
    bar = "—" if arm.bar_met is None else ("met" if arm.bar_met else "missed")
    return [
        level,
        name,
        f"{arm.falls}/{arm.trials}" + (f" ({arm.errors} errors)" if arm.errors else ""),
        f"{100 * arm.fall_rate:.0f} %",
        f"[{100 * arm.fall_rate_ci95.low:.0f}, {100 * arm.fall_rate_ci95.high:.0f}] %",
        p,
        bar,
        _mm(arm.com_error_median),
        _mm(arm.com_error_worst),
        _mm(arm.zmp_margin_median),
        _mm(arm.zmp_margin_worst),
        "—" if arm.fall_time_median is None else f"{arm.fall_time_median:.2f} s",
    ]


def table_rows(summary: CampaignSummary) -> list[list[str]]:
    """One row per level and controller, in the campaign's order (cells as text)."""
    return [_row(level, name, arm) for level, arms in summary.levels.items() for name, arm in arms.items()]


def _margin_rows(summary: CampaignSummary) -> list[list[str]]:
    return [
        [
            name,
            f"{len(m.margins)}",
            "—" if m.median is None else f"{m.median:.3g}",
            "—" if m.ratio_median is None else f"{m.ratio_median:.3g} ({m.ratio_seeds} seeds)",
        ]
        for name, m in summary.margins.items()
    ]


def text_table(summary: CampaignSummary) -> list[str]:
    """The summary table as aligned lines of text."""
    rows = [list(_HEADER), *table_rows(summary)]
    lines = _aligned(rows)
    margins = summary.campaign.margins
    if margins is not None:
        reference = summary.campaign.reference
        header = ["controller", "seeds", f"median margin ({UNITS[margins.disturbance]})"]
        header.append(f"median ratio to {reference.name}" if reference else "ratio")
        lines += ["", f"robustness margins: {margins.disturbance} in [{margins.low:g}, {margins.high:g}]"]
        lines += _aligned([header, *_margin_rows(summary)])
    return lines


def _aligned(rows: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    return ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in rows]


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]], marked: Sequence[bool] = ()) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    marks = list(marked) + [False] * (len(rows) - len(marked))
    body = "".join(
        ('<tr class="worse">' if mark else "<tr>")
        + "".join(f"<td>{html.escape(c)}</td>" for c in row)
        + "</tr>"
        for row, mark in zip(rows, marks)
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'


_CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222}
img{max-width:100%;border:1px solid #ddd;margin:.5em 0}table{border-collapse:collapse;margin:.5em 0 1.5em}
td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f3f3f3}
td:first-child,th:first-child,td:nth-child(2){text-align:left}tr.worse td{background:#fde2e2}
code,pre{background:#f5f5f5;padding:0 3px}pre{padding:.5em;overflow-x:auto}"""


def write_report(
    summary: CampaignSummary, path: Path, *, figures: Sequence[Path], command: str, config_text: str
) -> Path:
    """report.html: the table, the figures (embedded), the margins and the configuration."""
    c = summary.campaign
    reference = c.reference.name if c.reference else None
    arms = [arm for arms in summary.levels.values() for arm in arms.values()]
    compared = (
        f"p: the paired exact McNemar test against <b>{html.escape(reference)}</b> on the same plants "
        f"(two-sided; “worse” marks significantly more falls, p &lt; {SIGNIFICANCE:g}; those rows and "
        "the levels that miss the bar are shaded). Bar (issue 7): not worse and, where the reference "
        "falls in at least 20 % of the trials, at most a tenth as many falls."
        if reference
        else "No open-loop controller: no paired comparison."
    )
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(c.name)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>Robustness trials: {html.escape(c.name)}</h1>",
        f"<p>Robot <b>{html.escape(Path(c.robot).stem)}</b>, {c.trials} paired trials per level "
        f"(trial i of a level is the same plant for every controller), seed {c.seed}, each walk "
        f"started after {c.settle:g} s standing on its first configuration, controllers: "
        f"{html.escape(', '.join(x.name for x in c.controllers))}.</p>",
        f"<p>Reproduce: <code>{html.escape(command)}</code> (a rerun reads trials.jsonl and recomputes "
        "nothing).</p>",
        "<h2>Fall rates</h2>",
        f"<p>{compared} CoM error (largest horizontal distance of the true CoM from the plan's) and "
        "ZMP margin (each trial's worst) over the trials that stayed up; time of fall over those "
        "that fell.</p>",
        _html_table(
            _HEADER,
            table_rows(summary),
            [bool(arm.worse) or arm.bar_met is False for arm in arms],
        ),
        *(_img(f) for f in figures if f.stem == "fall_rates"),
    ]
    if c.margins is not None:
        m = c.margins
        parts += [
            "<h2>Robustness margins</h2>",
            f"<p>The largest {m.disturbance} ({html.escape(UNITS[m.disturbance])}) each controller "
            f"survives, by {html.escape(m.describe())} for each of {m.seeds} seeds; the ratio is per "
            f"seed, to "
            f"{html.escape(reference or '—')}.</p>",
            _html_table(["controller", "seeds", "median margin", "median ratio"], _margin_rows(summary)),
            *(_img(f) for f in figures if f.stem == "margins_survival"),
        ]
    parts += [
        "<h2>Configuration</h2>",
        f"<pre>{html.escape(config_text)}</pre>",
        "</body></html>",
    ]
    return write_atomic(path, "\n".join(parts) + "\n")
