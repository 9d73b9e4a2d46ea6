"""The sweep's plan and samples: labels, the base light setting, seeded view and frame draws."""

from __future__ import annotations

import numpy as np

from cloudbake.bench.sweep import (
    BakeSetting,
    LightSetting,
    SweepPlan,
    frame_sample,
    light_base,
    view_directions,
)
from cloudbake.shading.model import ModelParams
from cloudbake.views.layouts import make_layout


def test_labels_say_each_settings_knobs():
    assert LightSetting("slices", 64, 4).label == "slices K4 L64"
    assert LightSetting("exact", 256).label == "exact L256"
    assert BakeSetting(8, 64).label == "N8 t64" and BakeSetting(8, 64, 2).label == "N8 t64 ss2"


def test_light_times_compare_with_exact_at_the_default_buffer_else_the_first():
    default = LightSetting("exact", ModelParams().light_buffer)
    with_default = SweepPlan("a", light=(("L", LightSetting("exact", 32)), ("L", default)),
                             bake=(("frames", BakeSetting(4, 32)),))
    without = SweepPlan("b", light=(("L", LightSetting("slices", 64, 4)),),
                        bake=(("frames", BakeSetting(4, 32)),))
    assert light_base(with_default) == default
    assert light_base(without) == LightSetting("slices", 64, 4)


def test_view_directions_are_seeded_units_over_the_upper_hemisphere():
    views = view_directions(200, seed=3)
    np.testing.assert_allclose(np.linalg.norm(views, axis=1), 1.0)
    assert np.all(views[:, 1] >= 0.0)
    np.testing.assert_array_equal(views, view_directions(200, seed=3))
    assert not np.array_equal(views, view_directions(200, seed=4))


def test_frames_are_drawn_without_replacement_in_grid_order():
    frames = make_layout("hemi-octahedral", 4).frame_directions()
    picked = frame_sample(frames, 5, seed=1)
    flat = frames.reshape(-1, 3)
    rows = [int(np.flatnonzero((flat == d).all(axis=1))[0]) for d in picked]
    assert len(set(rows)) == 5 and rows == sorted(rows)
    assert len(frame_sample(frames, 100, seed=1)) == 16  # at most every frame
