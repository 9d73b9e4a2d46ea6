"""The light-pass benchmark runs and reports consistent rows (no timing asserted)."""

from __future__ import annotations

import math

import pytest

from cloudbake.bench.light_pass import bench_light_pass, format_table
from cloudbake.errors import CloudbakeError
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL


def test_light_pass_benchmark_rows_and_agreement(ctx):
    rows = bench_light_pass((300,), ModelParams(light_buffer=64), ctx=ctx)
    (row,) = rows
    trips = (row["readback_round_trips"], row["exact_round_trips"])
    assert row["particles"] == 300 and trips == (300, 1)
    assert row["max_rel_difference"] <= TOL.light_pass_rtol
    assert math.isclose(row["speedup"], row["readback_s"] / row["exact_s"])
    assert "300" in format_table(rows)


def test_light_pass_benchmark_fails_when_the_methods_disagree(ctx, monkeypatch):
    import cloudbake.bench.light_pass as bench

    real = bench.light_pass

    def skewed(ctx, cloud, light, params, method="exact", **kw):
        result = real(ctx, cloud, light, params, method, **kw)
        if method == "exact":
            result.transmittance[0] *= 0.9  # a wrong exact pass
        return result

    monkeypatch.setattr(bench, "light_pass", skewed)
    with pytest.raises(CloudbakeError, match="disagree at 200 particles"):
        bench_light_pass((200,), ModelParams(light_buffer=64), ctx=ctx)
