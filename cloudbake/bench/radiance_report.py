"""The radiance table of every model on both thirds, its README form, its chart rows and the
README's side-by-side picture (benchmarks/radiance_table.py runs them)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from cloudbake.bench.radiance import SUITE, model_images, model_rows, suite_groups, summarise
from cloudbake.shading.model import MODELS, ModelParams

#: Between these markers the README holds the table the CI test re-measures.
TABLE_START, TABLE_END = "<!-- radiance-table:start -->", "<!-- radiance-table:end -->"
_ROW = re.compile(r"^\|\s*(?P<model>[^|]+?)\s*\|\s*(?P<split>fitting|held_out)\s*\|\s*"
                  r"(?P<views>\d+)\s*\|\s*(?P<rel_rms>[\d.]+)\s*\|\s*(?P<flip>[\d.]+)\s*\|")


def judged_models(ks: tuple[int, ...] = (1, 2, 3, 4)) -> list[tuple[str, ModelParams]]:
    """harris, calibrated, and octaves at each K (its fitted constants otherwise)."""
    default_k = MODELS["octaves"]["octaves"]
    octaves = [(f"octaves K={k}" + (" (default)" if k == default_k else ""),
                ModelParams.named("octaves", octaves=k)) for k in ks]
    return [("harris", ModelParams.named("harris")),
            ("calibrated", ModelParams.named("calibrated")), *octaves]


def measure(ctx, models: list[tuple[str, ModelParams]], folder: Path = SUITE,
            flip: bool = True) -> tuple[list[dict], list[dict]]:
    """(per-view rows, per (model, split) summary) on the committed set."""
    groups = suite_groups(folder)
    rows = [row for name, params in models for row in model_rows(ctx, groups, name, params,
                                                                   flip)]
    return rows, summarise(rows)


def markdown_table(summary: list[dict]) -> str:
    """The README's table (between TABLE_START and TABLE_END)."""
    lines = [TABLE_START,
             "| model | third | views | relative RMS | mean HDR-FLIP | light pass s |",
             "|---|---|---|---|---|---|"]
    for s in summary:
        lines.append(f"| {s['model']} | {s['split']} | {s['views']} | {s['rel_rms']:.3f} | "
                     f"{s['flip']:.3f} | {s['light_seconds']:.3f} |")
    return "\n".join([*lines, TABLE_END])


def table_rows(readme: str, start: str, end: str, row: re.Pattern, what: str) -> list[re.Match]:
    """The lines of the README's table between the markers `start` and `end` that `row`
    matches (a table CI re-measures: tests/test_bench_radiance.py, tests/test_crossval.py)."""
    first, last = readme.find(start), readme.find(end)
    if first < 0 or last < first:
        raise ValueError(f"the README has no {what} table between its markers")
    return [m for m in (row.match(line.strip()) for line in readme[first:last].splitlines())
            if m]


def stated_figures(readme: str) -> dict[tuple[str, str], dict]:
    """{(model, split): {"views", "rel_rms", "flip"}} from the README's table."""
    return {(m["model"], m["split"]): {"views": int(m["views"]), "rel_rms": float(m["rel_rms"]),
                                       "flip": float(m["flip"])}
            for m in table_rows(readme, TABLE_START, TABLE_END, _ROW, "radiance")}


def _display(image: np.ndarray, exposure: float, zoom: int) -> np.ndarray:
    """8-bit sRGB of premultiplied radiance over black, `zoom`× nearest."""
    rgb = np.clip(image[..., :3] * exposure, 0.0, 1.0)
    srgb = np.where(rgb <= 0.0031308, 12.92 * rgb, 1.055 * np.power(rgb, 1 / 2.4) - 0.055)
    big = np.repeat(np.repeat(srgb, zoom, axis=0), zoom, axis=1)
    return (big * 255.0 + 0.5).astype(np.uint8)


def side_by_side(ctx, labels: list[str], models: list[tuple[str, ModelParams]], out: Path,
                 folder: Path = SUITE, zoom: int = 2) -> Path:
    """One row per view label: path tracer | each model, one exposure per row (the
    reference's 99th percentile to 0.9), written as a PNG."""
    groups = suite_groups(folder)
    rows = []
    for label in labels:
        group = next(g for g in groups if any(v.view.label == label for v in g.views))
        index = next(i for i, v in enumerate(group.views) if v.view.label == label)
        reference = group.views[index].image.astype(np.float64)
        exposure = 0.9 / max(float(np.percentile(reference[..., :3], 99)), 1e-12)
        tiles = [reference] + [model_images(ctx, group, params)[0][index]
                               for _, params in models]
        gap = np.full((reference.shape[0] * zoom, 2, 3), 255, np.uint8)
        row = [part for t in tiles for part in (_display(t, exposure, zoom), gap)][:-1]
        rows.append(np.concatenate(row, axis=1))
    picture = np.concatenate([p for r in rows for p in (r, np.full((2, *r.shape[1:]), 255,
                                                                   np.uint8))][:-1])
    spec = oiio.ImageSpec(picture.shape[1], picture.shape[0], 3, oiio.UINT8)
    output = oiio.ImageOutput.create(str(out))
    if output is None or not output.open(str(out), spec):
        raise OSError(f"cannot write {out}: {oiio.geterror()}")
    output.write_image(np.ascontiguousarray(picture))
    output.close()
    return out
