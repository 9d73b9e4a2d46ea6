"""The committed path-traced references (tests/references) and every model's error on them.

The error test needs no Mitsuba: it re-measures each model on the committed images and fails
where one is worse than the README's table states (plus a small margin). The test that
re-renders a view needs the `reference` extra and is skipped, with its reason, without it.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from cloudbake.bench.radiance import SUITE, relative_rms, suite_groups
from cloudbake.bench.radiance_report import judged_models, measure, stated_figures
from cloudbake.reference.suite import FITTING, HELD_OUT, SUNS, VIEWS
from cloudbake.reference.suite_render import noise_of, read_suite
from cloudbake.tolerances import TOL

README = Path(__file__).resolve().parents[1] / "README.md"
#: What a re-measurement may exceed the README's figure by: the table's rounding (0.0005) plus
#: llvmpipe-to-GPU rasterisation differences at 192 px (measured ≤ 0.001 on rel. RMS).
MARGIN_REL_RMS, MARGIN_FLIP = 0.005, 0.005


def test_the_set_covers_clouds_suns_and_views_and_splits_by_cloud():
    index, images = read_suite(SUITE)
    assert len(images) >= 60
    seen = {(s.view.cloud, s.view.sun, s.view.view) for s in images}
    assert seen == {(c, s[0], v) for c in FITTING + HELD_OUT for s in SUNS for v in VIEWS}
    by_split = {split: {s.view.cloud for s in images if s.view.split == split}
                for split in ("fitting", "held_out")}
    assert by_split["fitting"] == set(FITTING) and by_split["held_out"] == set(HELD_OUT)
    assert not by_split["fitting"] & by_split["held_out"]
    held_out = sum(s.view.split == "held_out" for s in images) / len(images)
    assert 0.25 <= held_out <= 0.4
    committed = sum(p.stat().st_size for p in SUITE.iterdir())
    assert committed < 2 * 1024 * 1024
    assert index["command"].startswith("PYTHONPATH=. python benchmarks/render_suite.py")
    assert all(r["spp"] >= 256 for r in index["views"])
    for item in images:
        assert item.image.shape == (index["size"], index["size"], 4)
        assert np.isfinite(item.image).all() and item.image[..., 3].max() > 0.05
    # Every cloud is still the one rendered (suite_groups checks each digest).
    assert len(suite_groups(SUITE)) == len(FITTING + HELD_OUT) * len(SUNS)


@pytest.mark.slow  # every model on all 60 committed views: ~15 s quiet
def test_every_model_is_as_good_as_the_readme_says(ctx):
    stated = stated_figures(README.read_text(encoding="utf-8"))
    _, summary = measure(ctx, judged_models())
    assert {(s["model"], s["split"]) for s in summary} == set(stated)
    worse = []
    for s in summary:
        figure = stated[(s["model"], s["split"])]
        assert s["views"] == figure["views"]
        if s["rel_rms"] > figure["rel_rms"] + MARGIN_REL_RMS or \
                s["flip"] > figure["flip"] + MARGIN_FLIP:
            worse.append(f"{s['model']} {s['split']}: rel RMS {s['rel_rms']:.4f} (README "
                         f"{figure['rel_rms']}), FLIP {s['flip']:.4f} (README {figure['flip']})")
    assert not worse, "; ".join(worse)


def test_the_error_measure_sees_a_wrong_radiance_scale():
    """The measure itself: 1.5× the reference is 0.5 off; the reference itself is 0 off."""
    _, images = read_suite(SUITE)
    reference = images[0].image.astype(np.float64)
    assert relative_rms(reference, reference) == 0.0
    assert relative_rms(1.5 * reference, reference) == pytest.approx(0.5)


def test_the_noise_estimate_of_two_renders():
    """Two renders R + n₁, R + n₂ with independent noise of RMS σ: one render's noise is
    σ·√N / ‖R‖ (N values); a 2× box filter of white noise halves it."""
    rng = np.random.default_rng(3)
    truth = np.full((48, 48, 3), 2.0)
    a, b = (truth + rng.normal(0.0, 0.2, truth.shape) for _ in range(2))
    # The standard error of an RMS from N values is 1/√(2N) of it; a 2× box keeps N/4 values.
    n = truth.size
    assert noise_of(a, b) == pytest.approx(0.1, rel=TOL.sigmas / math.sqrt(2 * n))
    assert noise_of(a, b, 2) == pytest.approx(0.05, rel=TOL.sigmas / math.sqrt(2 * n / 4))
    assert noise_of(truth, truth) == 0.0


@pytest.mark.skipif(importlib.util.find_spec("mitsuba") is None,
                    reason="mitsuba is not installed (pip install cloudbake[reference])")
def test_a_committed_view_re_renders_within_its_noise():
    """The cheapest view again at 1/4 of its spp with another seed: the same picture."""
    from cloudbake.reference.density import resolution_for
    from cloudbake.reference.pathtrace import path_traced_image
    from cloudbake.reference.suite import suite_cloud, sun_light
    from cloudbake.reference.suite_render import MAX_DEPTH, PHASE, G
    from cloudbake.shading.model import ModelParams

    index, images = read_suite(SUITE)
    item = min(images, key=lambda s: s.record["seconds"])
    cloud = suite_cloud(item.view.cloud)
    again = path_traced_image(cloud, [sun_light(item.view.sun)], ModelParams(),
                              item.view.direction, item.view.up, index["size"],
                              item.record["spp"] // 4, phase=PHASE, g=G,
                              resolution=resolution_for(cloud), max_depth=MAX_DEPTH, seed=777)
    assert relative_rms(again, item.image) < TOL.rerender_rms
    assert again[..., :3].mean() == pytest.approx(item.image[..., :3].mean(),
                                                  rel=TOL.rerender_mean_rtol)
    np.testing.assert_allclose(again[..., 3], item.image[..., 3], atol=TOL.rerender_alpha_atol)
