"""`cloudbake bench`: the benchmarks, each a ratio measured in one run (spec/quality.md)."""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

from cloudbake.errors import CloudbakeError


def _write_csv(path: Path, rows: list[dict]) -> None:
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def run_benchmarks(out: str | None, *, light_pass: bool = False, bake: bool = False,
                   accuracy: bool = False, quick: bool = False, counts: list[int] | None = None,
                   echo: Callable[[str], None] = print) -> dict:
    """Run the chosen benchmarks (all when none is chosen); tables to `echo`, CSV to `out`."""
    if accuracy:
        raise CloudbakeError("the speed–accuracy sweep (bench --accuracy) is not yet available")
    everything = not (light_pass or bake)
    folder = Path(out) if out else None
    if folder:
        folder.mkdir(parents=True, exist_ok=True)
    results: dict = {}
    if light_pass or everything:
        from cloudbake.bench.light_pass import bench_light_pass, format_table

        chosen = counts or ([1000, 10000] if quick else [1000, 10000, 100000])
        rows = bench_light_pass(chosen)
        echo(format_table(rows))
        results["light_pass"] = rows
        if folder:
            _write_csv(folder / "light_pass.csv", rows)
    if bake or everything:
        from cloudbake.bench.bake import bench_bake, format_bake_table

        row = bench_bake(particles=2000 if quick else 10_000)
        echo(format_bake_table(row))
        results["bake"] = row
        if folder:
            _write_csv(folder / "bake.csv", [row])
    return results
