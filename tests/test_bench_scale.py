"""A million particles bake within bounded memory (README, "Benchmarks": scale).

Each bake runs in a Python process of its own that reports its own peak resident set (the
operating system's count, independent of cloudbake), so the figure is the bake's and not the
test runner's. The bound is linear: the million-particle bake may use at most
PER_PARTICLE_BYTES per particle above a thousand-particle bake of the same settings (measured
on the development box: ~0.5 KiB per particle, every stage and copy included).
"""

from __future__ import annotations

import pytest

from cloudbake.bench.scale import bake_peak, format_scale_table

PER_PARTICLE_BYTES = 1024


@pytest.mark.slow  # whole bake processes, one of a million particles
def test_a_million_particles_bake_in_linear_memory(tmp_path):
    small = bake_peak(tmp_path, 1_000)
    huge = bake_peak(tmp_path, 1_000_000)
    assert (small["particles"], huge["particles"]) == (1_000, 1_000_000)
    per_particle = (huge["peak_mib"] - small["peak_mib"]) * 2**20 / (1_000_000 - 1_000)
    print(f"peak RSS: {small['peak_mib']:.0f} MiB at 1k, {huge['peak_mib']:.0f} MiB at 1M "
          f"({per_particle:.0f} B per particle)")
    assert per_particle <= PER_PARTICLE_BYTES


@pytest.mark.slow  # whole bake processes
def test_a_bakes_peak_is_its_own_not_the_parents(tmp_path):
    """The figure must not inherit the test runner's size (as getrusage's ru_maxrss does across
    fork and exec): with 1 GiB held here, a small bake still reports well under it."""
    import numpy as np

    ballast = np.ones(2**27)  # 1 GiB, touched
    peak = bake_peak(tmp_path, 1_000)["peak_mib"]
    assert ballast.sum() == 2**27 and peak < 800


@pytest.mark.slow  # whole bake processes
def test_the_scale_benchmark_reports_each_doubling():
    from cloudbake.bench.scale import bench_scale

    rows = bench_scale((1_000, 2_000), (2, 4), base_count=1_000)
    assert [(r["knob"], r["particles"], r["frames"]) for r in rows] == [
        ("particles", 1_000, "2x2"), ("particles", 2_000, "2x2"),
        ("frames", 1_000, "2x2"), ("frames", 1_000, "4x4")]
    assert all(0 < r["seconds"] < r["process_s"] and r["peak_mib"] > 0 for r in rows)
    table = format_scale_table(rows).splitlines()
    assert len(table) == 2 + len(rows) and "× memory" in table[1]


def test_the_table_gives_each_row_as_a_ratio_to_the_one_before_of_its_knob():
    rows = [{"knob": "particles", "particles": 1_000, "frames": "2x2", "seconds": 1.0,
             "peak_mib": 100.0},
            {"knob": "particles", "particles": 2_000, "frames": "2x2", "seconds": 2.5,
             "peak_mib": 150.0},
            {"knob": "frames", "particles": 1_000, "frames": "2x2", "seconds": 1.0,
             "peak_mib": 100.0},
            {"knob": "frames", "particles": 1_000, "frames": "4x4", "seconds": 3.0,
             "peak_mib": 400.0}]
    lines = format_scale_table(rows).splitlines()
    assert [line.split() for line in lines[2:]] == [
        ["particles", "1000", "2x2", "1.00", "100"],
        ["particles", "2000", "2x2", "2.50", "150", "2.50", "1.50"],
        ["frames", "1000", "2x2", "1.00", "100"],  # a new knob starts again
        ["frames", "1000", "4x4", "3.00", "400", "3.00", "4.00"]]
