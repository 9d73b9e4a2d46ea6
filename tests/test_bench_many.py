"""The bake-many benchmark runs every way of baking and reports consistent rows (no timing
asserted: the figures are for `cloudbake bench --many` to print)."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("distributed", reason="bake-many needs the 'many' extra (Dask distributed)")
pytestmark = pytest.mark.slow  # Dask clusters and whole CLI processes


def test_many_benchmark_row():
    from cloudbake.bench.many import bench_many, format_many_table

    row = bench_many(repeats=1, particles=200, options={"frames": 2, "tile": 32}, assets=3)
    assert (row["assets"], row["particles"], row["frames"], row["tile"]) == (3, 200, 2, 32)
    for key in ("processes_s", "in_process_s", "dask_1_worker_s", "dask_2_workers_s",
                "cluster_start_and_close_s", "killed_run_s"):
        assert row[key] > 0
    assert math.isclose(row["speedup_2_workers_vs_processes"],
                        row["processes_s"] / row["dask_2_workers_s"])
    assert math.isclose(row["overhead_per_asset_s"],
                        (row["dask_1_worker_s"] - row["in_process_s"]) / 3)
    assert 0 < row["bakes_on_the_worker_s"] < row["dask_1_worker_s"]
    assert math.isclose(row["overhead_per_asset_in_run_s"],
                        (row["dask_1_worker_s"] - row["bakes_on_the_worker_s"]) / 3)
    assert row["rerun_skipped"] == 3  # the rerun had nothing to do
    # the SIGKILLed worker's bake was run again, whole, and nothing failed
    assert (row["killed_asset_status"], row["killed_asset_attempts"]) == ("baked", 2)
    assert row["killed_run_failed"] == 0
    assert "best of 1" in format_many_table(row)
