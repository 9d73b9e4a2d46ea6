"""The bake-many benchmark runs every way of baking and reports consistent rows (no timing
asserted: the figures are for `cloudbake bench --many` to print)."""

from __future__ import annotations

import math

import pytest

from cloudbake.bench.many import format_many_table


@pytest.mark.slow  # Dask clusters and whole bake processes
def test_many_benchmark_row():
    pytest.importorskip("distributed", reason="bake-many needs the 'many' extra (Dask distributed)")
    from cloudbake.bench.many import bench_many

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


def test_the_table_states_each_figure_against_its_target():
    row = {"assets": 8, "particles": 5000, "frames": 8, "tile": 64, "repeats": 3,
           "processes_s": 40.0, "in_process_s": 20.0, "dask_1_worker_s": 24.0,
           "dask_2_workers_s": 16.0, "speedup_2_workers_vs_processes": 2.5,
           "speedup_2_vs_1_worker": 1.5, "overhead_per_asset_s": 0.5,
           "cluster_start_and_close_s": 2.0, "overhead_per_asset_after_start_s": 0.25,
           "bakes_on_the_worker_s": 21.0, "overhead_per_asset_in_run_s": 0.375,
           "rerun_nothing_to_do_s": 1.25, "rerun_skipped": 8, "killed_after_s": 3.0,
           "killed_run_s": 20.0, "killed_run_vs_2_workers": 1.25, "killed_asset_status": "baked",
           "killed_asset_attempts": 2, "killed_run_failed": 0}
    lines = format_many_table(row).splitlines()
    assert lines[0] == ("bake-many: 8 generated assets of 5000 particles, 8×8 frames of 64 px "
                        "(one run; wall seconds, best of 3)")
    assert lines[4].split()[3:7] == ["16.00", "s", "2.50×", "the"]
    assert "(target ≥ 1.3×), 1.50× 1 worker" in lines[4]
    assert "0.500 s (target ≤ 0.5 s)" in lines[5]
    assert "= 0.375 s per asset" in lines[7]
    assert lines[8].endswith("1.25 s   (8 skipped; target < 5 s)")
    assert "the killed bake baked after 2 tries, 0 failed" in lines[9]
