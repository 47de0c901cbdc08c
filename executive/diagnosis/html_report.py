"""report.html: one self-contained page a person opens in a browser, its plots drawn with
matplotlib and embedded as PNG, no file or network fetched.

It shows the gap stages, each stage's success rate real against sim with intervals, the
histograms of the most divergent signals for sim, real and sim plus the best candidate, the
candidates' ranking, the gap before against after, and the stage table.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after the backend is chosen
import numpy as np  # noqa: E402

from ..record.log_reader import TrialRecord  # noqa: E402
from .where import signal_values, wilson_interval  # noqa: E402

TOP_SIGNALS = 6
REAL_COLOUR, SIM_COLOUR, BEST_COLOUR = "#c0392b", "#2c7fb8", "#27ae60"


def _png(figure: plt.Figure) -> str:
    """Return the figure as an <img> of an embedded PNG, and close it."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    plt.close(figure)
    data = base64.b64encode(buffer.getvalue()).decode()
    return f'<img alt="plot" src="data:image/png;base64,{data}">'


def rates_plot(report: dict) -> str:
    """Return the per-stage success rates, real against sim, each with its Wilson interval."""
    stages = list(report["stages"])
    figure, axes = plt.subplots(figsize=(8, 3.2))
    x = np.arange(len(stages))
    for offset, side, colour in ((-0.18, "real", REAL_COLOUR), (0.18, "sim", SIM_COLOUR)):
        rates, lows, highs = [], [], []
        for stage in stages:
            entry = report["stages"][stage]
            n = entry[f"{side}_attempts"]
            rate = entry[f"{side}_rate"]
            lo, hi = wilson_interval(round(rate * n), n) if n else (rate, rate)
            rates.append(rate if n else 0.0)
            lows.append(max(rate - lo, 0.0) if n else 0.0)
            highs.append(max(hi - rate, 0.0) if n else 0.0)
        axes.bar(x + offset, rates, width=0.36, color=colour, label=side,
                 yerr=[lows, highs], capsize=3)
    for index, stage in enumerate(stages):
        if stage in report["gap_stages"]:
            axes.annotate("gap", (index, 1.02), ha="center", color=REAL_COLOUR)
    axes.set_xticks(x, stages, rotation=20)
    axes.set_ylim(0, 1.1)
    axes.set_ylabel("conditional success")
    axes.legend(loc="lower left")
    return _png(figure)


def most_divergent(report: dict, count: int = TOP_SIGNALS) -> list[tuple[str, str, dict]]:
    """Return the ``count`` signals with the smallest adjusted p-values, as (stage, name,
    entry)."""
    found = [(stage, name, entry) for stage, s in report["stages"].items()
             for name, entry in s["signals"].items()]
    return sorted(found, key=lambda f: (f[2].get("p_adjusted", 1.0), -f[2]["statistic"]))[:count]


def signal_plot(stage: str, name: str, entry: dict, real: Sequence[TrialRecord],
                sim: Sequence[TrialRecord], best: Sequence[TrialRecord] = ()) -> str:
    """Return the histograms of one signal for real, sim and (when ``best`` trials are given)
    sim plus the best candidate."""
    sides = [("sim", sim, SIM_COLOUR), ("real", real, REAL_COLOUR)]
    if best:
        sides.append(("sim + best", best, BEST_COLOUR))
    values = {side: np.concatenate(signal_values(trials, stage).get(name, [np.array([])]))
              for side, trials, _ in sides}
    figure, axes = plt.subplots(figsize=(4.2, 2.8))
    both = np.concatenate(list(values.values()))
    bins = np.histogram_bin_edges(both, bins=20) if both.size else 10
    for side, _, colour in sides:
        if values[side].size:
            axes.hist(values[side], bins=bins, alpha=0.5, color=colour, density=True,
                      label=f"{side} ({values[side].size})")
    axes.set_title(f"{stage}: {name}\nenergy {entry['statistic']:.3g}, "
                   f"p adj {entry.get('p_adjusted', float('nan')):.3g}", fontsize=9)
    axes.legend(fontsize=8)
    return _png(figure)


def ranking_table(report: dict) -> str:
    """Return the candidates' ranking as HTML: effect, fitted parameters with intervals, and
    held-out closure."""
    rows = []
    for entry in report.get("ranking", []):
        params = "; ".join(f"{html.escape(k)} = {v:.3g} [{lo:.3g}, {hi:.3g}]"
                           for (k, v), (lo, hi) in zip(entry["params"].items(),
                                                       entry["interval"].values(), strict=True))
        closure = entry["closure_heldout"]
        shown = "-" if closure is None or not np.isfinite(closure) else f"{closure:.0%}"
        rows.append(f"<tr><td>{html.escape(entry['effect'])}</td><td>{params}</td>"
                    f"<td>{shown}</td></tr>")
    return ('<table id="ranking"><tr><th>candidate</th><th>fitted (95% interval)</th>'
            "<th>held-out closure</th></tr>" + "".join(rows) + "</table>")


def before_after_plot(report: dict) -> str:
    """Return the held-out gap before and after the best model, overall and per stage."""
    before, after = report["gap_before_by_stage"], report["gap_after_by_stage"]
    stages = ["overall", *before]
    b = [report["gap_before"], *before.values()]
    a = [report["gap_after"], *(after.get(st, 0.0) for st in before)]
    figure, axes = plt.subplots(figsize=(6, 3))
    x = np.arange(len(stages))
    axes.bar(x - 0.18, b, width=0.36, color=SIM_COLOUR, label="sim (before)")
    axes.bar(x + 0.18, a, width=0.36, color=BEST_COLOUR, label="sim + best (after)")
    axes.set_xticks(x, stages, rotation=20)
    axes.set_ylabel("held-out gap")
    axes.axhline(0, color="black", linewidth=0.6)
    axes.legend(fontsize=8)
    return _png(figure)


def which_section(report: dict) -> str:
    """Return the page's which-and-how-far section."""
    if report.get("which", "run") != "run":
        return f'<h2>Which effect</h2><p id="which">{html.escape(report["which"])}.</p>'
    best = report["best"]
    if best is None or report["unexplained"]:
        residual = ", ".join(report["residual_signals"]) or "none"
        said = (f"<strong>Unexplained</strong> by every candidate; still disagreeing: "
                f"{html.escape(residual)}.")
    else:
        members = [best] if isinstance(best, dict) else best
        said = "Best: <strong>" + " + ".join(html.escape(m["effect"]) for m in members) + \
            f"</strong>, closing {report['closure_heldout']:.0%} of the held-out gap."
    return (f'<h2>Which effect</h2><p id="which">{said} Gap on the held-out trials: '
            f"{report['gap_before']:.1f} before, {report['gap_after']:.1f} after.</p>"
            f'<div id="before-after">{before_after_plot(report)}</div>'
            f"<h3>Candidates</h3>{ranking_table(report)}")


def stage_table(report: dict) -> str:
    """Return the stage table as HTML."""
    rows = []
    for stage, s in report["stages"].items():
        lo, hi = s["ci"]
        rows.append(
            f"<tr><td>{html.escape(stage)}</td><td>{s['real_rate']:.1%}</td>"
            f"<td>{s['sim_rate']:.1%}</td><td>[{lo:+.1%}, {hi:+.1%}]</td>"
            f"<td>{s.get('rate_p_adjusted', float('nan')):.3g}</td>"
            f"<td>{len(s['signals'])}</td></tr>")
    return ("<table><tr><th>stage</th><th>real rate</th><th>sim rate</th>"
            "<th>95% interval, real - sim</th><th>rate p (adjusted)</th><th>signals tested</th>"
            "</tr>" + "".join(rows) + "</table>")


def write_html(report: dict, real: Sequence[TrialRecord], sim: Sequence[TrialRecord],
               path: str | Path, best: Sequence[TrialRecord] = ()) -> Path:
    """Write report.html for ``report`` (from ``pipeline.diagnose``, or ``where.compare``
    alone) to ``path``, ``best`` being trials of the sim plus the best candidate; return it."""
    gaps = ", ".join(report["gap_stages"]) or "none"
    signals = "".join(signal_plot(stage, name, entry, real, sim, best)
                      for stage, name, entry in most_divergent(report))
    which = which_section(report) if "which" in report else ""
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Sim-to-real diagnosis</title>
<style>
body {{ font-family: sans-serif; margin: 2em; max-width: 70em; }}
table {{ border-collapse: collapse; }} td, th {{ border: 1px solid #bbb; padding: 0.3em 0.6em; }}
img {{ margin: 0.3em; }}
</style></head><body>
<h1>Sim-to-real diagnosis</h1>
<p id="summary">{report['real_trials']} real trials against {report['sim_trials']} simulated;
{report['tests']} tests adjusted together (Holm), level {report['alpha']}.
Gap stages, the first to diverge first: <strong id="gaps">{html.escape(gaps)}</strong>.</p>
<h2>Success per stage</h2>
<div id="rates">{rates_plot(report)}</div>
<h2>The most divergent signals</h2>
<div id="signals">{signals}</div>
{which}
<h2>Stages</h2>
{stage_table(report)}
</body></html>
"""
    path = Path(path)
    path.write_text(page)
    return path
