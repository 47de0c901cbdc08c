"""The declutter benchmark beside Dex-Net MM's Table II, drawn with matplotlib (Agg backend):
grasp success per class with standard-error bars, and each class bin's true and false
positives, ours beside the paper's."""

from __future__ import annotations

from pathlib import Path


class PlotUnavailable(RuntimeError):
    """matplotlib, which ``--plot`` draws with, is not installed."""


def _pyplot():
    """Return matplotlib's pyplot on the Agg backend. Raises PlotUnavailable without
    matplotlib."""
    try:
        import matplotlib
    except ImportError as err:
        raise PlotUnavailable("--plot needs matplotlib, which is not installed: "
                              "pip install matplotlib") from err
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def check_plot_path(out: Path) -> None:
    """Check, before the trials run, that ``out`` can be drawn: matplotlib is installed, its
    folder exists and matplotlib writes its suffix. Raises PlotUnavailable or ValueError."""
    plt = _pyplot()
    if not out.parent.is_dir():
        raise ValueError(f"the folder {str(out.parent)!r} does not exist")
    kinds = plt.figure().canvas.get_supported_filetypes()
    plt.close("all")
    suffix = out.suffix.lstrip(".").lower()
    if suffix not in kinds:
        raise ValueError(f"cannot draw a {suffix or 'suffix-less'!r} file; name one of "
                         f"{', '.join('.' + k for k in sorted(kinds))}")


def declutter_plot(result: dict, out: Path) -> Path:
    """Draw ``result`` (``declutter.aggregate``'s figures) beside the paper's and write it to
    ``out``; return ``out``. Error bars are one standard error, sqrt(p(1-p)/n), for ours and
    for the paper's (its printed +- over 1.96).

    Raises PlotUnavailable without matplotlib, ValueError when matplotlib cannot write ``out``.
    """
    plt = _pyplot()
    import numpy as np

    paper = result["paper"]
    classes = list(paper["per_class"]) + [
        c for c in result["per_class"] if c not in paper["per_class"]]
    x = np.arange(len(classes))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    ours = [result["per_class"].get(c, {}) for c in classes]
    theirs = [paper["per_class"].get(c, {}) for c in classes]

    def pct(rows: list[dict], key: str) -> list[float]:
        return [100 * (r.get(key) or 0.0) for r in rows]

    left.bar(x - 0.2, pct(ours, "success_rate"), 0.4, yerr=pct(ours, "se"), capsize=3,
             label=f"ours ({result['trials']} trials)", color="tab:blue")
    left.bar(x + 0.2, pct(theirs, "success_rate"), 0.4, yerr=pct(theirs, "se"), capsize=3,
             label=f"Dex-Net MM ({paper['trials']} trials)", color="tab:gray")
    for i, row in enumerate(ours):
        if row.get("attempts"):
            left.annotate(f"{row['successful_grasps']}/{row['attempts']}", (x[i] - 0.2, 102),
                          ha="center", fontsize=7)
    left.set_xticks(x, classes)
    left.set_ylim(0, 125)
    left.set_ylabel("grasp success, % (bars: 1 SE)")
    left.set_title("Table II: grasp success per class")
    left.legend(loc="upper center", ncol=2, fontsize=8)

    def counts(source: dict, key: str) -> list[int]:
        return [source.get(c, {}).get(key, 0) for c in classes]

    width = 0.2
    right.bar(x - 1.5 * width, counts(result["bins"], "tp"), width, color="tab:green",
              label="TP, ours")
    right.bar(x - 0.5 * width, counts(paper["bins"], "tp"), width, color="tab:green",
              alpha=0.45, label="TP, Dex-Net MM")
    right.bar(x + 0.5 * width, counts(result["bins"], "fp"), width, color="tab:red",
              label="FP, ours")
    right.bar(x + 1.5 * width, counts(paper["bins"], "fp"), width, color="tab:red",
              alpha=0.45, label="FP, Dex-Net MM")
    right.set_xticks(x, classes)
    right.set_ylabel("objects in the class's bin, summed over trials")
    right.set_title(f"Table II: bins (ours {result['objects']} objects, "
                    f"paper {paper['objects']})")
    tallest = max([*counts(result["bins"], "tp"), *counts(paper["bins"], "tp"), 1])
    right.set_ylim(0, 1.3 * tallest)
    right.legend(loc="upper center", ncol=2, fontsize=8)
    fig.suptitle(f"{result['mission']}: {result['placed_correct']} of {result['objects']} "
                 f"placed right, {result['attempts']} grasp attempts (Dex-Net MM: "
                 f"{paper['placed_correct']} of {paper['objects']}, {paper['attempts']})",
                 fontsize=10)
    try:
        fig.savefig(out, dpi=120)
    except (OSError, ValueError) as err:
        raise ValueError(f"cannot write {out}: {err}") from err
    finally:
        plt.close(fig)
    return out
