"""The speed–accuracy chart: error against time per reference, Pareto fronts marked.

matplotlib (the `chart` extra) is imported only here and only when a chart is drawn, with the
Agg backend, so a machine without it still gets the CSV.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cloudbake.bench.errors import pareto_front
from cloudbake.bench.sweep import SweepResult

MISSING_CHART = "the chart needs matplotlib: pip install cloudbake[chart]"
#: Use a log axis when the values span more than this ratio.
LOG_SPAN = 10.0
#: Small enough for the README (≤ 150 KB), large enough to read the labels.
FIGSIZE, DPI = (11.0, 12.5), 72
MARKERS = {"exact": "o", "slices": "^", "readback": "s", "frames": "o", "tile": "s",
           "supersample": "D", "model option": "*", "parallax": "P"}


@dataclass(frozen=True)
class Panel:
    """One reference: which rows, which time (x) and which error (y) it plots."""

    title: str
    stages: tuple[str, ...]
    x: str
    y: str
    xlabel: str
    ylabel: str


#: The bake's panels share one x axis, the seconds to render the atlas frames: (title, y, ylabel).
BAKE_PANELS = (
    ("impostor (runtime.reconstruct) vs a direct eye-pass render", "recon_rel_rms",
     "relative RMS of RGBA at random views"),
    ("impostor at frame directions vs a direct render (tile, supersampling)", "frame_rel_rms",
     "relative RMS of RGBA at frame directions"),
    ("impostor alpha vs the numpy transmittance oracle", "alpha_mean_abs",
     "mean |Δ alpha| at random views"),
)
PANELS = (
    Panel("per-particle light vs the oracle recurrence (reference/light_pass.py)", ("light pass",),
          "seconds", "light_rel_rms", "light pass seconds (sweep cloud)",
          "relative RMS of I_k vs oracle at the finest L"),
    *(Panel(title, ("bake", "parallax", "volumetric"), "seconds", y,
            "seconds to render the atlas frames",
            ylabel)
      for title, y, ylabel in BAKE_PANELS),
    Panel("radiance vs Mitsuba 3 path tracer, cross-validated by cloud (held-out folds)",
          ("model",), "radiance_seconds", "held_out_rel_rms",
          "light pass seconds (mean per held-out cloud and sun)",
          "relative RMS as baked, mean over folds"),
)


def _log_if_wide(axis_setter, values: list[float]) -> None:
    positive = [v for v in values if v > 0]
    if positive and max(positive) / min(positive) > LOG_SPAN:
        axis_setter("log")


def _draw_panel(ax, panel: Panel, rows: list[dict], empty_note: str, note: str = "") -> None:
    chosen = [r for r in rows if r["stage"] in panel.stages
              and r.get(panel.x) is not None and r.get(panel.y) is not None]
    ax.set_title(panel.title + (f"\n{textwrap.fill(note, 75)}" if note else ""), fontsize=9)
    ax.set_xlabel(panel.xlabel, fontsize=8)
    ax.set_ylabel(panel.ylabel, fontsize=8)
    ax.tick_params(labelsize=7)
    if not chosen:
        ax.text(0.5, 0.5, textwrap.fill(empty_note, 55), ha="center", va="center",
                fontsize=8, transform=ax.transAxes)
        ax.set_xticks([])
        ax.set_yticks([])
        return
    xs = [float(r[panel.x]) for r in chosen]
    ys = [float(r[panel.y]) for r in chosen]
    front = pareto_front(xs, ys)
    # Settings with (nearly) equal errors sit in a row: slanted labels stay apart.
    level = np.asarray(ys)
    crowded = np.sum(np.abs(level[:, None] - level[None, :]) <= 0.01 * np.abs(level)) > \
        2 * len(ys)
    for r, x, y in zip(chosen, xs, ys, strict=True):
        kind = r["method"] if r["stage"] == "light pass" else r["knob"]
        ax.scatter(x, y, marker=MARKERS.get(kind, "o"), s=28, color="tab:gray", zorder=2)
        ax.annotate(r["setting"], (x, y), textcoords="offset points", xytext=(3, 3),
                    fontsize=6, rotation=60 if crowded else 0)
    fx, fy = [xs[i] for i in front], [ys[i] for i in front]
    ax.plot(fx, fy, drawstyle="steps-post", color="tab:red", lw=1.2, zorder=1,
            label="Pareto front")
    ax.scatter(fx, fy, s=46, facecolors="none", edgecolors="tab:red", zorder=3)
    _log_if_wide(ax.set_xscale, xs)
    _log_if_wide(ax.set_yscale, ys)
    if crowded:
        ax.margins(y=0.4)  # room above the row for its slanted labels
    from matplotlib.ticker import NullFormatter

    for axis in (ax.xaxis, ax.yaxis):
        axis.set_minor_formatter(NullFormatter())  # minor log labels collide
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="best")


def _eye_pass_note(rows: list[dict]) -> str:
    parts = [f"{r['setting']}: mean {r['alpha_mean_abs']:.0e}, max {r['alpha_max_abs']:.0e}"
             for r in rows if r["stage"] == "eye pass"]
    return "(direct eye pass vs it: " + "; ".join(parts) + ")" if parts else ""


def _draw_notes(ax, notes: list[str]) -> None:
    """The last panel: what each error is measured against, in words."""
    ax.axis("off")
    text = "\n\n".join(textwrap.fill(note, 70) for note in notes)
    ax.text(0.0, 1.0, "References\n\n" + text, va="top", ha="left", fontsize=7,
            transform=ax.transAxes)


def write_chart(result: SweepResult, path: str | Path, *, subtitle: str = "") -> Path | None:
    """Draw the four panels to a PNG at `path`; None (nothing written) without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, axes = plt.subplots(3, 2, figsize=FIGSIZE, dpi=DPI)
    radiance_note = next((n for n in result.notes if n.startswith("radiance not measured")),
                         "radiance not measured")
    notes = {"alpha_mean_abs": _eye_pass_note(result.rows)}
    panels = np.ravel(axes)
    for ax, panel in zip(panels, PANELS, strict=False):
        _draw_panel(ax, panel, result.rows, radiance_note, notes.get(panel.y, ""))
    _draw_notes(panels[len(PANELS)], result.notes)
    name = result.plan.name if result.plan else "sweep"
    fig.suptitle(f"cloudbake speed–accuracy sweep ({name}); lower left is better, "
                 f"red: Pareto front" + (f"\n{subtitle}" if subtitle else ""), fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    out = Path(path)
    fig.savefig(out, format="png", metadata={"Software": None}, pil_kwargs={"optimize": True})
    plt.close(fig)
    return out
