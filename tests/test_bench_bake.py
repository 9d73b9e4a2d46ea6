"""The bake benchmark runs and reports consistent rows (no timing asserted)."""

from __future__ import annotations

import math
import sys

import pytest

from cloudbake.bench.bake import bench_bake, format_bake_table
from cloudbake.errors import CloudbakeError


@pytest.mark.slow  # it times a whole `cloudbake bake` process
def test_bake_benchmark_row(ctx):
    row = bench_bake(particles=300, frames=4, cell=32, repeats=1)
    assert (row["particles"], row["frames"], row["atlas"]) == (300, "4x4", "128x128")
    assert row["bake_s"] > 0 and row["bare_s"] > 0
    assert math.isclose(row["ratio"], row["bake_s"] / row["bare_s"])
    # the whole process does everything the in-process bake does, and more (start-up, files)
    assert row["whole_s"] > row["bake_s"]
    assert math.isclose(row["whole_ratio"], row["whole_s"] / row["bare_s"])
    assert row["whole_cpu_s"] > 0
    assert math.isclose(row["whole_cpu_ratio"], row["whole_cpu_s"] / row["bare_cpu_s"])
    assert math.isclose(row["depth_ratio"], row["whole_s"] / row["plain_s"])
    assert math.isclose(row["depth_cpu_ratio"], row["whole_cpu_s"] / row["plain_cpu_s"])
    assert math.isclose(row["spread_ratio"], row["spread_s"] / row["plain_s"])
    assert math.isclose(row["spread_cpu_ratio"], row["spread_cpu_s"] / row["plain_cpu_s"])
    table = format_bake_table([row, bench_bake(particles=200, frames=2, cell=32, repeats=1,
                                               whole=False)])
    assert "best of 1" in table
    table, rest = table.split("\ndepth map (issue #24")
    depth, files = rest.split("\nfiles of an already-rendered atlas")  # the files column
    depth, spread = depth.split("\ndepth and spread maps")
    assert [line.split()[0] for line in depth.splitlines()[1:]] == ["300"]  # timed whole
    assert [line.split()[0] for line in spread.splitlines()[1:]] == ["300"]
    assert table.splitlines()[-2].split()[7:9] == ["-", "-"]  # no whole process timed
    assert table.splitlines()[-2].split()[-2:] == ["-", "-"]
    assert set(row["files"]) == {"1 thread", "2 threads", "host"}
    assert len(files.splitlines()) == 4  # the timed row only


def test_whole_bake_failure_is_a_clear_error(ctx, monkeypatch):
    import cloudbake.bench.bake as bench

    monkeypatch.setattr(bench, "_cloudbake_command", lambda: [sys.executable, "-c",
                                                              "import sys; sys.exit(1)"])
    with pytest.raises(CloudbakeError, match="the timed bake failed"):
        bench_bake(particles=100, frames=2, cell=32, repeats=1)
