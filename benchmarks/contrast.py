"""How each model's light falls across the cloud, against the path tracer's, on the held-out
views of tests/references_wide/crossval.json (each rendered with its own fold's recorded
constants): the slope of log model luminance on log reference luminance over the lit pixels
(bench/crossval.contrast_slope; 1 is right, below 1 a light too flat), by view type, cloud
character and sun band. Part of issue 23's search for where `octaves` goes wrong.

    PYTHONPATH=. python benchmarks/contrast.py
"""

from __future__ import annotations

import json

from cloudbake.bench.crossval import WIDE, contrast_breakdown, cv_set, held_out_rows
from cloudbake.bench.crossval_report import fitted_from_record
from cloudbake.gl.context import shared_context

MODELS = ("calibrated", "octaves")

if __name__ == "__main__":
    saved = json.loads((WIDE / "crossval.json").read_text(encoding="utf-8"))
    fitted = fitted_from_record(saved)
    rows = held_out_rows(shared_context(), cv_set(labels=saved["views"]),
                         {m: fitted[m] for m in MODELS}, flip=False, contrast=True)
    for key in ("view", "character", "band"):
        print(f"\n| {key} | views | " + " | ".join(MODELS) + " |")
        print("|---|---|" + "---|" * len(MODELS))
        table = contrast_breakdown(rows, key)
        for value in dict.fromkeys(r[key] for r in table):
            cells = {r["model"]: r for r in table if r[key] == value}
            views = next(iter(cells.values()))["views"]
            print(f"| {value} | {views} | " + " | ".join(
                f"{cells[m]['median']:.2f} ({cells[m]['q1']:.2f}–{cells[m]['q3']:.2f})"
                if m in cells else "–" for m in MODELS) + " |")
