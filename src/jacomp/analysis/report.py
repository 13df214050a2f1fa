"""Figures in the style of Figs. 6–10, every series as CSV and JSON, and a self-contained HTML report."""

from __future__ import annotations

import base64
import csv
import html
import itertools
import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..atomic import replacing, save_figure, write_atomic
from . import conditioning as cond
from .trajectory_analysis import TrajectoryAnalysis

__all__ = ["plot_figures", "write_report", "write_series"]

_K_COLORS = ("k", "tab:blue", "tab:green", "tab:orange", "tab:red", "tab:purple", "tab:brown")


def _save(fig: Figure, path: Path) -> Path:
    return save_figure(fig, path, dpi=110)


def _shade_support(ax: Axes, analysis: TrajectoryAnalysis) -> None:
    if analysis.support is None:
        return
    right = analysis.support == 1
    ax.fill_between(
        analysis.t,
        0,
        1,
        where=right,
        transform=ax.get_xaxis_transform(),
        color="0.9",
        lw=0,
        label="right sole support",
    )


def plot_figures(analysis: TrajectoryAnalysis, out: Path) -> dict[str, Path]:
    """fig6_singular_values.png … fig10_gamma.png in ``out``."""
    t, s = analysis.t, analysis.series
    figures: dict[str, Path] = {}

    fig = Figure(figsize=(9, 5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    _shade_support(top, analysis)
    top.plot(t, s["sigma_1"], label="σ₁ (largest)")
    top.plot(t, s["sigma_m"], label="σ_m (smallest)")
    top.set_ylabel("singular values of J#")
    top.legend(fontsize=8)
    _shade_support(bottom, analysis)
    bottom.plot(t, s["kappa"], color="tab:red", label="κ = σ₁/σ_m")
    bottom.set_ylabel("κ (eq. 5)")
    bottom.set_xlabel("t [s]")
    bottom.legend(fontsize=8)
    fig.suptitle(
        f"Fig. 6: singular values and condition number of J# along the trajectory ({analysis.task_sets[0]})",
        fontsize=10,
    )
    figures["fig6"] = _save(fig, out / "fig6_singular_values.png")

    fig = Figure(figsize=(9, 3.5), layout="constrained")
    ax = fig.add_subplot()
    _shade_support(ax, analysis)
    for task_set, style in zip(analysis.task_sets, ("-", "--", ":", "-.")):
        ax.semilogy(t, s[f"kappa[{task_set}]"], style, label=task_set)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("κ")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 7: condition numbers of the Jacobians of each task set", fontsize=10)
    figures["fig7"] = _save(fig, out / "fig7_task_sets.png")

    fig = Figure(figsize=(9, 3.5), layout="constrained")
    ax = fig.add_subplot()
    _shade_support(ax, analysis)
    ax.plot(t, s["delta"], color="tab:purple")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"Δ per {analysis.T * 1e3:g} ms sample")
    ax.set_title("Fig. 8: difference measure Δ(t) = Σ|J#(t) − J#(t − T)| (eq. 6)", fontsize=10)
    figures["fig8"] = _save(fig, out / "fig8_difference.png")

    for key, title, name, log in (
        (
            "kappa_sr",
            "Fig. 9: condition number of the SR-inverse J* for each k",
            "fig9_sr_condition.png",
            True,
        ),
        ("gamma", "Fig. 10: error measure Γ = Σ|J J* − I| (eq. 17) for each k", "fig10_gamma.png", False),
    ):
        fig = Figure(figsize=(9, 3.5), layout="constrained")
        ax = fig.add_subplot()
        for k, color in zip(analysis.k_values, itertools.cycle(_K_COLORS)):
            values = s[f"{key}[{k:g}]"]
            mark = " (recommended)" if k == analysis.recommendation.k else ""
            (ax.semilogy if log else ax.plot)(
                t, values, color=color, lw=1.2 if mark else 0.9, label=f"k = {k:g}{mark}"
            )
        ax.set_xlabel("t [s]")
        ax.set_ylabel("κ(J*)" if log else "Γ")
        ax.legend(fontsize=8, ncol=3)
        ax.set_title(title, fontsize=10)
        figures[name.split("_")[0]] = _save(fig, out / name)
    if analysis.damping:
        fig = Figure(figsize=(9, 5), layout="constrained")
        top, bottom = fig.subplots(2, 1, sharex=True)
        for (policy, result), color in zip(analysis.damping.items(), itertools.cycle(_K_COLORS[1:])):
            top.plot(t, result.gain, color=color, lw=1, label=policy)
            bottom.semilogy(t, np.maximum(result.error, 1e-16), color=color, lw=1, label=policy)
        top.set_ylabel("gain ‖q̇‖/‖ẋ‖ [rad/m]")
        bottom.set_ylabel("error ‖J q̇ − ẋ‖/‖ẋ‖")
        bottom.set_xlabel("t [s]")
        top.legend(fontsize=8, ncol=2)
        fig.suptitle(
            "Damping policies on the same trajectory: a demand along the weakest task direction", fontsize=10
        )
        figures["fig11"] = _save(fig, out / "fig11_damping.png")
    return figures


def write_series(analysis: TrajectoryAnalysis, out: Path) -> tuple[Path, Path]:
    """series.csv (one column per series, one row per sample) and summary.json."""
    names = ["t", *analysis.series]
    columns = [analysis.t, *analysis.series.values()]
    for policy, result in analysis.damping.items():
        for field_name in ("gain", "error", "k"):
            names.append(f"{field_name}[{policy}]")
            columns.append(getattr(result, field_name))
    if analysis.support is not None:
        names.append("support")
        columns.append(analysis.support.astype(float))
    csv_path = out / "series.csv"
    with replacing(csv_path) as temporary, temporary.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        writer.writerows(np.column_stack(columns).tolist())
    summary = {
        "robot": analysis.robot,
        "trajectory": analysis.trajectory,
        "samples": len(analysis.t),
        "period": analysis.T,
        "task_sets": analysis.task_sets,
        "constraints": analysis.constraints,
        "rows": analysis.rows,
        "series": {name: cond.summary(values) for name, values in analysis.series.items()},
        "recommended_k": analysis.recommendation.k,
        "rule": analysis.recommendation.rule,
        "k_table": [row._asdict() for row in analysis.recommendation.table],
        "worst_instants": [w.__dict__ for w in analysis.worst],
        "damping": {
            policy: {"gain": cond.summary(r.gain), "error": cond.summary(r.error)}
            for policy, r in analysis.damping.items()
        },
    }
    json_path = out / "summary.json"
    write_atomic(json_path, json.dumps(_finite(summary), indent=2, allow_nan=False))
    return csv_path, json_path


def _finite(value: object) -> object:
    """JSON has no inf or NaN (κ is inf at a singularity): they become null."""
    if isinstance(value, dict):
        return {key: _finite(v) for key, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, (np.integer, np.bool_)):
        return value.item()
    return value


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'


def _table(header: list[str], rows: Sequence[Sequence[object]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>"
        + "".join(f"<td>{html.escape(v if isinstance(v, str) else f'{v:.4g}')}</td>" for v in row)
        + "</tr>"
        for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


_CSS = """body{font-family:system-ui,sans-serif;max-width:980px;margin:2em auto;color:#222}
img{max-width:100%;border:1px solid #ddd;margin:.5em 0}table{border-collapse:collapse;margin:.5em 0 1.5em}
td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f3f3f3}
td:first-child,th:first-child{text-align:left}code{background:#f5f5f5;padding:0 3px}"""


def write_report(analysis: TrajectoryAnalysis, out: str | Path) -> Path:
    """Figures, series.csv, summary.json and report.html (images embedded) in folder ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures = plot_figures(analysis, out)
    csv_path, json_path = write_series(analysis, out)
    s = analysis.series
    stats = []
    for name, values in s.items():
        summary = cond.summary(values)
        stats.append(
            [name, summary["min"], summary["median"], summary["max"], float(analysis.t[summary["argmax"]])]
        )
    worst = [
        [f"{w.t:.3f}", w.kappa, w.sigma_min, ", ".join(f"{j} ({c:.2f})" for j, c in w.joints)]
        for w in analysis.worst
    ]
    rec = analysis.recommendation
    k_rows = [
        [
            f"{row.k:g}",
            row.gamma_max,
            row.gamma_percentile,
            row.within_budget,
            row.kappa_max,
            row.kappa_median,
            "yes" if row.meets_rule else "no",
        ]
        for row in rec.table
    ]
    support = (
        "<p>Floating base: the Jacobians act through the joints with the support sole held; the support is "
        "the plan's stance foot (in double support the previous stance foot), shaded where it is the "
        "right sole. "
        "Δ jumps where the support changes, since J# is then taken with another foot held.</p>"
        if analysis.support is not None
        else ""
    )
    extra = ""
    if analysis.damping:
        rows = [
            [
                policy,
                float(np.median(r.gain)),
                float(r.gain.max()),
                float(np.median(r.error)),
                float(r.error.max()),
                "—" if np.isnan(r.k).all() else float(np.nanmax(r.k)),
            ]
            for policy, r in analysis.damping.items()
        ]
        extra = (
            "<h2>Damping policies (beyond a fixed k)</h2><p>Each policy answers the same demand, a task "
            "velocity of 0.1 m/s along the weakest task direction u_m(t) of J: the gain ‖q̇‖/‖ẋ‖ measures "
            "robustness, the error ‖J q̇ − ẋ‖/‖ẋ‖ accuracy. The adaptive thresholds are the 25th "
            "percentiles of manipulability and σ_m along this trajectory; their largest damping is the "
            "largest k compared. Formulas and references: <code>jacomp.damping</code>.</p>"
            + _table(["policy", "median gain", "max gain", "median error", "max error", "max k"], rows)
            + _img(figures["fig11"])
        )
    body = f"""<h1>jacomp analysis: {html.escape(analysis.robot)} {html.escape(analysis.trajectory)}</h1>
<p>{len(analysis.t)} samples every {analysis.T * 1e3:g} ms ({analysis.t[-1] - analysis.t[0]:.2f} s).
Primary task set <code>{html.escape(analysis.task_sets[0])}</code>{
        f", constraints <code>{html.escape(analysis.constraints)}</code>" if analysis.constraints else ""
    }: m = {analysis.rows}
rows. Equations and figures refer to Wollherr &amp; Buss, Sec. IV–V.</p>{support}
<h2>Recommended SR weighting: k = {rec.k:g}</h2><p>{html.escape(rec.rule)}.</p>
{
        _table(
            [
                "k",
                "worst Γ",
                f"Γ, {rec.percentile:g}th pct.",
                "share within budget",
                "worst κ(J*)",
                "median κ(J*)",
                "meets rule",
            ],
            k_rows,
        )
    }
<h2>Worst instants (largest κ) and the joints of the weakest direction</h2>
<p>The weakest direction is the right singular vector of J for σ_m(J): the joint motion J# amplifies most.</p>
{_table(["t [s]", "κ", "σ_m(J)", "dominant joints (|component|)"], worst)}
<h2>Figures</h2>
{_img(figures["fig6"])}{_img(figures["fig7"])}{_img(figures["fig8"])}{_img(figures["fig9"])}{
        _img(figures["fig10"])
    }
{extra}
<h2>Series</h2>
{_table(["series", "min", "median", "max", "t of max [s]"], stats)}
<p>Every series, one row per sample: <code>{csv_path.name}</code>; summaries: <code>{
        json_path.name
    }</code>.</p>"""
    path = out / "report.html"
    write_atomic(
        path,
        f"<!doctype html><html><head><meta charset='utf-8'><title>jacomp analysis</title>"
        f"<style>{_CSS}</style></head><body>{body}</body></html>",
    )
    return path
