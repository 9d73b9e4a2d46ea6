"""The radiance table: the README form round-trips through stated_figures, and the models
judged (the figures: tests/test_bench_radiance.py)."""

from __future__ import annotations

import pytest

from cloudbake.bench.radiance import summarise
from cloudbake.bench.radiance_report import (
    TABLE_END,
    TABLE_START,
    judged_models,
    markdown_table,
    stated_figures,
)
from cloudbake.shading.model import MODELS

ROWS = [  # per-view rows as model_rows gives them
    {"model": "harris", "view": "wisp-sun35-front", "split": "held_out", "rel_rms": 0.3,
     "flip": 0.2, "light_seconds": 0.01},
    {"model": "harris", "view": "wisp-sun35-side", "split": "held_out", "rel_rms": 0.4,
     "flip": 0.4, "light_seconds": 0.01},
    {"model": "harris", "view": "tower-sun65-front", "split": "fitting", "rel_rms": 0.5,
     "flip": 0.1, "light_seconds": 0.03},
]


def test_the_summary_is_the_rms_of_views_and_the_mean_light_pass_per_cloud_and_sun():
    held_out, fitting = sorted(summarise(ROWS), key=lambda s: s["split"], reverse=True)
    assert (held_out["split"], held_out["views"]) == ("held_out", 2)
    assert held_out["rel_rms"] == pytest.approx((0.5 * (0.3**2 + 0.4**2)) ** 0.5)
    assert held_out["flip"] == pytest.approx(0.3)
    assert held_out["light_seconds"] == pytest.approx(0.01)  # one pass for that cloud and sun
    assert (fitting["views"], fitting["rel_rms"]) == (1, 0.5)


def test_the_readme_table_reads_back_what_it_states():
    summary = summarise(ROWS)
    table = markdown_table(summary)
    assert table.startswith(TABLE_START) and table.endswith(TABLE_END)
    readme = "# README\n\nsome text\n\n" + table + "\n\nmore text\n"
    stated = stated_figures(readme)
    for s in summary:
        figures = stated[(s["model"], s["split"])]
        assert figures["views"] == s["views"]
        assert figures["rel_rms"] == pytest.approx(s["rel_rms"], abs=5e-4)  # printed at 3 places
        assert figures["flip"] == pytest.approx(s["flip"], abs=5e-4)


def test_a_readme_without_the_table_is_an_error():
    with pytest.raises(ValueError, match="no radiance table"):
        stated_figures("# nothing here\n")


def test_the_models_judged_are_harris_calibrated_and_each_k():
    names = [name for name, _ in judged_models((1, 2))]
    default_k = MODELS["octaves"]["octaves"]
    assert names[:2] == ["harris", "calibrated"]
    assert names[2:] == [f"octaves K={k}" + (" (default)" if k == default_k else "")
                         for k in (1, 2)]
    assert [p.octaves for _, p in judged_models((1, 2))[2:]] == [1, 2]
