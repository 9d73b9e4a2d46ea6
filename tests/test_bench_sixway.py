"""`cloudbake bench --sixway` at a small size: it runs, reports both routes, and fails a fast
route over its documented tolerance (no timed assertion: times are printed, not checked)."""

from __future__ import annotations

import math

import pytest

from cloudbake.bench.sixway import (
    bench_sixway_errors,
    bench_sixway_time,
    check_fast_tolerance,
    format_sixway_table,
)
from cloudbake.errors import CloudbakeError


def test_small_sixway_benchmark_reports_both_routes(ctx):
    errors = bench_sixway_errors(particles=400, frames=3, tile=32)
    assert set(errors["errors"]) == {"exact", "fast"}
    for values in errors["errors"].values():
        assert len(values) == errors["suns"] == 8
        assert all(math.isfinite(v) and 0 < v < 0.05 for v in values)
    check_fast_tolerance(errors)
    timing = bench_sixway_time(particles=300, frames=2, tile=32)
    assert timing["sixway_s"] > timing["maps_s"] > 0 and timing["ratio"] > 0
    table = format_sixway_table(timing, errors)
    assert "six-way/plain" in table and "fast vs exact" in table


def test_a_fast_route_over_its_tolerance_fails_the_benchmark():
    over = {"fast_vs_exact": {"sixway_positive": (0.5, 0.9), "sixway_negative": (0.0, 0.0)}}
    with pytest.raises(CloudbakeError, match="sixway_positive"):
        check_fast_tolerance(over)
