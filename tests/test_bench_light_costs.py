"""What each operation of the exact light pass costs: every one compiles, runs and is timed."""

from __future__ import annotations

import numpy as np

from cloudbake.bench.light_costs import OPERATIONS, primitive_costs


def test_every_primitive_cost_compiles_and_runs(ctx):
    costs = primitive_costs(ctx, dispatches=1, repeats=1)
    assert list(costs) == [op.lower() for op in OPERATIONS]
    assert all(np.isfinite(ns) and ns > 0 for ns in costs.values()), costs
