"""The cross-validation's record (crossval.json), its README tables, and reading them back."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from cloudbake.bench.crossval import (
    MEASURES,
    WIDE,
    breakdown,
    cv_set,
    fold_means,
    held_out_rows,
)
from cloudbake.bench.radiance_report import table_rows

#: Between these markers the README holds the figures tests/test_crossval.py re-measures.
TABLE_START, TABLE_END = "<!-- crossval-table:start -->", "<!-- crossval-table:end -->"
_ROW = re.compile(r"^\|\s*(?P<model>[^|]+?)\s*\|\s*(?P<views>\d+)\s*\|\s*(?P<folds>\d+)\s*\|"
                  r"\s*(?P<rel_rms>[\d.]+)\s*\|\s*(?P<flip>[\d.]+)\s*\|\s*(?P<pattern>[\d.]+)\s*\|")
BREAKDOWN_START, BREAKDOWN_END = "<!-- crossval-breakdown:start -->", \
    "<!-- crossval-breakdown:end -->"
BREAKDOWNS = ("view", "character", "band")
CROSS_VALIDATED = ("harris", "calibrated", "octaves")
#: The octaves model lit by chords (shading/light/chords.py), cross-validated beside them.
CHORDS = "octaves, lit by chords"
#: The breakdowns' columns: those of CROSS_VALIDATED and CHORDS that the record has.
BREAKDOWN_MODELS = (*CROSS_VALIDATED, CHORDS)
#: What benchmarks/crossval.py recorded: the views, the folds, each fold's constants.
RECORD = WIDE / "crossval.json"


def figures_table(figures: list[dict]) -> str:
    """The README's table of means over folds (between TABLE_START and TABLE_END)."""
    lines = [TABLE_START,
             "| model | held-out views | folds | relative RMS as baked | HDR-FLIP | "
             "pattern (exposure per view) |", "|---|---|---|---|---|---|"]
    for f in figures:
        lines.append(f"| {f['model']} | {f['views']} | {f['folds']} | {f['rel_rms']:.3f} | "
                     f"{f['flip']:.3f} | {f['pattern']:.3f} |")
    return "\n".join([*lines, TABLE_END])


def breakdown_table(cells: list[dict], key: str, models: list[str] | None = None) -> str:
    """Relative RMS as baked / pattern (× median brightness) per model (columns) and `key`
    value (rows): the cells of crossval.breakdown."""
    models = models or list(dict.fromkeys(c["model"] for c in cells))
    values = sorted({c[key] for c in cells})
    lines = [f"| {key} | views | " + " | ".join(models) + " |",
             "|---|---|" + "---|" * len(models)]
    for v in values:
        mine = {c["model"]: c for c in cells if c[key] == v}
        lines.append(f"| {v} | {mine[models[0]]['views']} | " + " | ".join(
            f"{mine[m]['rel_rms']:.2f} / {mine[m]['pattern']:.2f} (×{mine[m]['brightness']:.2f})"
            for m in models) + " |")
    return "\n".join(lines)


def breakdowns(saved: dict, models: tuple[str, ...] | None = None) -> str:
    """The README's three breakdown tables (view type, character, sun band); `models`: the
    columns (default: BREAKDOWN_MODELS that `saved` has)."""
    models = models or tuple(m for m in BREAKDOWN_MODELS if m in saved["fitted"])
    return "\n\n".join([BREAKDOWN_START] + [breakdown_table(saved["breakdown"][k], k,
                                                             list(models))
                                             for k in BREAKDOWNS] + [BREAKDOWN_END])


def fill_readme(readme: str, saved: dict) -> str:
    """`readme` with its table and breakdowns (between their markers) from `saved`."""
    for start, end, text in ((TABLE_START, TABLE_END, figures_table(saved["figures"])),
                             (BREAKDOWN_START, BREAKDOWN_END, breakdowns(saved))):
        a, b = readme.find(start), readme.find(end)
        if a < 0 or b < a:
            raise ValueError(f"the README has no {start} … {end}")
        readme = readme[:a] + text + readme[b + len(end):]
    return readme


def record(command: str, cvset_notes: list[str], labels: list[str], folds: dict[str, int],
           fitted: dict, rows: list[dict]) -> dict:
    """What crossval.json holds: inputs, per-fold constants, figures, breakdowns."""
    return {"command": command, "views": labels, "notes": cvset_notes, "folds": folds,
            "fitted": {m: {str(f): e for f, e in per.items()} for m, per in fitted.items()},
            "figures": fold_means(rows),
            "breakdown": {k: breakdown(rows, k) for k in BREAKDOWNS},
            "measures": list(MEASURES)}


def stated_figures(readme: str) -> dict[str, dict]:
    """{model: {"views", "folds", "rel_rms", "flip", "pattern"}} from the README's table."""
    return {m["model"]: {"views": int(m["views"]), "folds": int(m["folds"]),
                         **{k: float(m[k]) for k in MEASURES}}
            for m in table_rows(readme, TABLE_START, TABLE_END, _ROW, "cross-validation")}


def fitted_from_record(saved: dict) -> dict[str, dict[int, dict]]:
    """crossval.json's "fitted" with integer folds (held_out_rows' form)."""
    return {m: {int(f): e for f, e in per.items()} for m, per in saved["fitted"].items()}


def cross_validated_rows(ctx, record: Path = RECORD,
                         models: tuple[str, ...] = CROSS_VALIDATED) -> list[dict] | None:
    """held_out_rows of `models` on the views `record` lists, each rendered with its own
    fold's recorded constants (what tests/test_crossval.py checks against the README); None
    where there is no record."""
    if not record.exists():
        return None
    saved = json.loads(record.read_text(encoding="utf-8"))
    fitted = fitted_from_record(saved)
    return held_out_rows(ctx, cv_set(labels=saved["views"]), {m: fitted[m] for m in models})


def chart_rows(rows: list[dict], columns: tuple[str, ...]) -> list[dict]:
    """Sweep rows (stage "model") for the chart's radiance panel, one per model of `rows`: the
    mean over folds of its held-out relative RMS as baked (and HDR-FLIP), against its mean
    light-pass seconds per held-out (cloud, sun)."""
    out = []
    for figure in fold_means(rows):
        seconds = {r["group"]: r["light_seconds"] for r in rows if r["model"] == figure["model"]}
        row = dict.fromkeys(columns)
        row.update(stage="model", knob="model option", setting=figure["model"], method="exact",
                   radiance_seconds=float(np.mean(list(seconds.values()))),
                   held_out_rel_rms=figure["rel_rms"], held_out_flip=figure["flip"])
        out.append(row)
    return out
