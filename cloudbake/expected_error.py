"""The reconstruction error to expect at a chosen grid (`inspect`'s `expected_reconstruction`;
README, "Depth maps and parallax blending").

`inspect` renders nothing, so it cannot measure a cloud's own error (a bake with --maps depth
does: report.json's `reconstruction`). What it can say honestly is what was measured on
reference clouds of different character at the same layout and tile (TABLE_FILE, written by
cloudbake/bench/expected.py), log–log interpolated between the measured grids, never
extrapolated, and labelled as expected, not measured on this cloud.
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

TABLE_FILE = Path(__file__).with_name("expected_error.json")
NOTE = ("expected, not measured on this cloud: the impostor panel's relative RMS at 24 random "
        "views on reference clouds (bench/expected.py), log–log interpolated at this grid; a "
        "bake with --maps depth measures its own (report.json, reconstruction)")
COLUMNS = ("colour_plain", "colour_parallax", "alpha_plain", "alpha_parallax",
           "colour_volumetric", "alpha_volumetric")


@cache
def load_table(path: Path = TABLE_FILE) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8"))


def interpolate(points: list[tuple[int, float]], n: float) -> float | None:
    """The error at N = n, log–log between the measured (N, error) that straddle it; None
    outside the measured grids."""
    points = sorted(points)
    exact = [e for m, e in points if m == n]
    if exact:  # a measured grid: its measurement, not exp(log(·)) of it
        return exact[0]
    for (n0, e0), (n1, e1) in zip(points, points[1:], strict=False):
        if n0 <= n <= n1:
            t = (math.log(n) - math.log(n0)) / (math.log(n1) - math.log(n0))
            return math.exp(math.log(e0) + t * (math.log(e1) - math.log(e0)))
    return None


def expected_reconstruction(layout: str, convention: str, cols: int, rows: int,
                            tile: int, table: dict | None = None) -> dict:
    """`inspect`'s entry for one plan: per reference cloud, the COLUMNS at this grid,
    or `why` there is none (another layout or convention, a grid outside the table)."""
    table = table or load_table()
    entry = {"expected": True, "note": NOTE, "measured_tile": table["tile"]}
    if (layout, convention) != (table["layout"], table["convention"]) or cols != rows:
        return {**entry, "why": f"measured for {table['layout']} ({table['convention']}) "
                                "N×N grids only"}
    grids = [r["frames"] for r in next(iter(table["clouds"].values()))["rows"]]
    if not grids[0] <= cols <= grids[-1]:
        return {**entry, "why": f"measured at {', '.join(map(str, grids))} frames only"}
    clouds = {kind: {c: round(interpolate([(r["frames"], r[c]) for r in record["rows"]],
                                          cols), 3) for c in COLUMNS}
              for kind, record in table["clouds"].items()}
    if tile != table["tile"]:
        entry["tile_note"] = (f"measured at tile {table['tile']}; this plan's {tile} changes "
                              "the part of the error the tile's resolution makes")
    return {**entry, "frames": cols, "clouds": clouds}
