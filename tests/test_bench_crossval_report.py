"""The chart's radiance panel from the cross-validation (bench/crossval_report.py): one row per
model, the mean over folds of the held-out error, against the mean light-pass seconds per
held-out (cloud, sun); and what bench --accuracy says without a record."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.bench.crossval_report import chart_rows, cross_validated_rows
from cloudbake.bench.sweep import COLUMNS


def _row(model, fold, cloud, rel_rms, flip, seconds):
    return {"model": model, "fold": fold, "group": ("wide", cloud, "sun0"), "rel_rms": rel_rms,
            "pattern": rel_rms / 2, "flip": flip, "brightness": 1.0, "light_seconds": seconds}


ROWS = [  # two views of one (cloud, sun) in fold 0, one view in fold 1, for two models
    _row("octaves", 0, "a", 0.3, 0.1, 0.02), _row("octaves", 0, "a", 0.4, 0.3, 0.02),
    _row("octaves", 1, "b", 0.1, 0.2, 0.05),
    _row("harris", 0, "a", 2.0, 0.5, 0.01), _row("harris", 0, "a", 2.0, 0.5, 0.01),
    _row("harris", 1, "b", 1.0, 0.3, 0.01),
]


def test_one_row_per_model_the_mean_over_folds_against_seconds_per_group():
    rows = chart_rows(ROWS, COLUMNS)
    assert [r["setting"] for r in rows] == ["octaves", "harris"]
    assert all(set(r) == set(COLUMNS) and r["stage"] == "model" for r in rows)
    octaves, harris = rows
    # Fold 0 pools its two views (√ mean e²), fold 1 has one; the figure is their mean.
    assert octaves["held_out_rel_rms"] == pytest.approx((np.sqrt((0.09 + 0.16) / 2) + 0.1) / 2)
    assert octaves["held_out_flip"] == pytest.approx((0.2 + 0.2) / 2)
    # Seconds: one light pass per (cloud, sun), not per view: (0.02 + 0.05) / 2.
    assert octaves["radiance_seconds"] == pytest.approx(0.035)
    assert harris["held_out_rel_rms"] == pytest.approx(1.5)


def test_no_record_no_rows(tmp_path, ctx):
    assert cross_validated_rows(ctx, tmp_path / "crossval.json") is None
