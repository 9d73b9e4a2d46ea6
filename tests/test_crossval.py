"""Cross-validation by cloud (cloudbake/bench/crossval*.py) and the README's figures.

The figures test needs no Mitsuba: it renders every held-out view recorded in
tests/references_wide/crossval.json with its own fold's fitted constants (recorded there by
benchmarks/crossval.py), re-measures the three measures, and fails where a model is worse than
the README's table states, plus a small margin.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cloudbake.bench.crossval import (
    WIDE,
    assign_folds,
    contrast_breakdown,
    contrast_slope,
    cv_set,
    fold_means,
    held_out_rows,
    pattern_rms,
)
from cloudbake.bench.crossval_report import fitted_from_record, stated_figures
from cloudbake.reference.wide import FOLDS

README = Path(__file__).resolve().parents[1] / "README.md"
RECORD = WIDE / "crossval.json"
#: The table's rounding (0.0005) plus llvmpipe-to-GPU rasterisation differences at 192 px
#: (tests/test_radiance_references.py's margins).
MARGIN = {"rel_rms": 0.005, "flip": 0.005, "pattern": 0.005}


def test_folds_deal_each_character_round_the_folds():
    characters = {f"d{i}": "dense" for i in range(4)} | {f"t{i}": "thin" for i in range(4)}
    folds = assign_folds(characters, wide=set(characters))
    for f in range(FOLDS):
        assert sorted(characters[c] for c in folds if folds[c] == f) == ["dense", "thin"]
    assert folds == assign_folds(dict(reversed(characters.items())), wide=set(characters))


def test_the_pattern_measure_ignores_exposure_only():
    rng = np.random.default_rng(5)
    reference = rng.uniform(0.0, 1.0, (48, 48, 4))
    assert pattern_rms(3.0 * reference, reference) == pytest.approx(0.0, abs=1e-7)
    # A wrong pattern: the left half twice as bright. The oracle is the minimum over a fine
    # grid of exposures of the plain relative RMS (24 px, 2× box).
    wrong = reference.copy()
    wrong[:, :24, :3] *= 2.0
    box = [x[..., :3].reshape(24, 2, 24, 2, 3).mean(axis=(1, 3)) for x in (wrong, reference)]
    grid = np.linspace(0.3, 1.2, 90001)
    errors = [np.linalg.norm(k * box[0] - box[1]) / np.linalg.norm(box[1]) for k in grid[::90]]
    assert pattern_rms(wrong, reference) == pytest.approx(min(errors), abs=1e-4)


def test_the_contrast_slope_is_the_power_of_the_light():
    # A grey reference constant on the evaluation size's 2 × 2 blocks (so the box filter is
    # exact); a model that is k · reference^p has log-luminance slope p, at any exposure k.
    rng = np.random.default_rng(9)
    grey = np.repeat(np.repeat(rng.uniform(0.01, 1.0, (24, 24)), 2, 0), 2, 1)
    reference = np.stack([grey, grey, grey, np.ones_like(grey)], axis=-1)
    for p, k in ((1.0, 1.0), (0.6, 3.0), (1.4, 0.2)):
        model = reference.copy()
        model[..., :3] = k * reference[..., :3] ** p
        assert contrast_slope(model, reference) == pytest.approx(p, abs=1e-6)  # float32 boxes
    # Only the lit pixels count: the faint ones (under 5 % of the brightest) may be anything.
    dim = reference.copy()
    dim[..., :3] = np.where(reference[..., :3] < 0.04, 7.0, reference[..., :3])
    assert contrast_slope(dim, reference) == pytest.approx(1.0, abs=1e-6)
    assert contrast_slope(np.zeros_like(reference), reference) is None
    rows = [{"model": "m", "view": "side", "contrast": c} for c in (0.5, 0.6, 0.7, None)]
    (entry,) = contrast_breakdown(rows, "view")
    assert (entry["views"], entry["median"]) == (3, pytest.approx(0.6))


def test_fold_means_pool_each_fold_then_average():
    rows = [{"model": "m", "fold": 0, "rel_rms": 0.3, "pattern": 0.1, "flip": 0.2},
            {"model": "m", "fold": 0, "rel_rms": 0.4, "pattern": 0.1, "flip": 0.4},
            {"model": "m", "fold": 1, "rel_rms": 0.1, "pattern": 0.3, "flip": 0.0}]
    (entry,) = fold_means(rows)
    assert entry["views"] == 3 and entry["folds"] == 2
    assert entry["rel_rms"] == pytest.approx((np.sqrt((0.09 + 0.16) / 2) + 0.1) / 2)
    assert entry["pattern"] == pytest.approx(0.2)
    assert entry["flip"] == pytest.approx(0.15)


@pytest.mark.slow  # every model re-renders the 106 held-out views: ~60 s on 2 cores
@pytest.mark.skipif(not RECORD.exists(), reason="no crossval.json: run benchmarks/crossval.py")
def test_every_model_is_as_good_as_the_readme_says(ctx):
    saved = json.loads(RECORD.read_text(encoding="utf-8"))
    cvset = cv_set(labels=saved["views"])
    assert cvset.folds == saved["folds"]
    assert len(set(cvset.folds.values())) >= 4
    rows = held_out_rows(ctx, cvset, fitted_from_record(saved))
    stated = stated_figures(README.read_text(encoding="utf-8"))
    measured = {f["model"]: f for f in fold_means(rows)}
    assert set(measured) == set(stated)
    worse = []
    for model, figure in stated.items():
        got = measured[model]
        assert (got["views"], got["folds"]) == (figure["views"], figure["folds"]), model
        worse += [f"{model} {m}: {got[m]:.4f} (README {figure[m]})" for m in MARGIN
                  if got[m] > figure[m] + MARGIN[m]]
    assert not worse, "; ".join(worse)
