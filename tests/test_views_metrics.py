"""Harris–Lastra metrics: angular coverage against analytic and brute-force oracles, the
frame and tile choices they drive."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.tolerances import TOL
from cloudbake.views.layouts import make_layout
from cloudbake.views.metrics import (
    DEFAULT_ANGLE_TOLERANCE_DEG,
    angular_coverage,
    blend_coverage,
    choose_frames,
    choose_tile,
    evaluate_tile,
    measure_coverage,
)
from tests.clouds import random_directions
from tests.convergence import ConvergenceCheck


def _brute_force_coverage(layout, count: int, seed: int) -> float:
    """Max over random covered directions of the angle to the nearest frame (independent)."""
    d = random_directions(count, seed, upper=layout.name == "hemi-octahedral")
    frames = layout.frame_directions().reshape(-1, 3)
    best = np.max(d @ frames.T, axis=1)
    return math.degrees(float(np.arccos(np.clip(best.min(), -1, 1))))


def test_octahedral_3x3_is_the_six_axes_covering_radius():
    # 3 × 3 octahedral nodes are ±x, ±y, ±z: the farthest point is a cube corner.
    expected = math.degrees(math.acos(1 / math.sqrt(3)))
    assert angular_coverage(make_layout("octahedral", 3)) == pytest.approx(expected,
                                                                       abs=TOL.angle_deg)


def test_hemi_octahedral_3x3_analytic_voronoi_vertex():
    # Nodes: straight up plus 8 horizon directions 45° apart. The worst view is equidistant
    # from up and two neighbours at azimuth 22.5°: tan(elevation) = cos(22.5°).
    elevation = math.atan(math.cos(math.radians(22.5)))
    expected = 90.0 - math.degrees(elevation)
    got = angular_coverage(make_layout("hemi-octahedral", 3))
    assert got == pytest.approx(expected, abs=TOL.angle_deg)


@pytest.mark.parametrize("name,n", [("hemi-octahedral", 6), ("octahedral", 7), ("latlong", 5)])
def test_coverage_agrees_with_brute_force_sampling(name, n):
    layout = make_layout(name, n)
    measured = angular_coverage(layout)
    sampled = _brute_force_coverage(layout, 200_000, seed=n)
    # Never below what random views reach, and not far above (random sampling falls short).
    assert sampled - TOL.angle_deg <= measured <= sampled + 0.5


def test_coverage_falls_as_the_grid_grows():
    ConvergenceCheck("angular coverage").check(
        {n: angular_coverage(make_layout("hemi-octahedral", n)) for n in range(2, 18)})
    blends = {n: blend_coverage(make_layout("hemi-octahedral", n)) for n in (4, 8, 16)}
    ConvergenceCheck("blend coverage").check(blends)
    assert blends[16] > 0


def test_default_tolerance_chooses_16x16_hemi_octahedral():
    layout, achieved = choose_frames("hemi-octahedral")
    assert (layout.cols, layout.rows) == (16, 16)
    assert achieved <= DEFAULT_ANGLE_TOLERANCE_DEG
    assert angular_coverage(make_layout("hemi-octahedral", 15)) > DEFAULT_ANGLE_TOLERANCE_DEG


def test_choose_frames_picks_the_smallest_grid_meeting_the_tolerance():
    at_8 = angular_coverage(make_layout("octahedral", 8))
    at_7 = angular_coverage(make_layout("octahedral", 7))
    layout, achieved = choose_frames("octahedral", (at_7 + at_8) / 2)
    assert (layout.cols, achieved) == (8, pytest.approx(at_8))
    latlong, _ = choose_frames("latlong", 30.0)
    assert latlong.cols == 2 * latlong.rows - 1


def test_choose_frames_refuses_what_it_cannot_do():
    with pytest.raises(CloudbakeError, match="raise the tolerance"):
        choose_frames("hemi-octahedral", 1.0, max_frames=8)
    with pytest.raises(CloudbakeError):
        choose_frames("explicit", 5.0)
    with pytest.raises(CloudbakeError):
        choose_frames("hemi-octahedral", 0.0)


def test_measure_coverage_records_its_method():
    coverage = measure_coverage(make_layout("hemi-octahedral", 4), samples=5000)
    assert coverage.samples == 5000 and "5000" in coverage.method
    assert coverage.nearest_deg > 0 and coverage.blend_deg > 0


def test_default_tile_is_256_texels_in_a_4096_atlas():
    tile = choose_tile(radius=3.0)
    required = 1080 * 3.0 / (8 * 3.0 * math.tan(math.radians(30)))
    assert tile.required_texels == pytest.approx(required)
    assert (tile.cell, tile.gutter, tile.content) == (256, 8, 240)
    assert 16 * tile.cell == 4096 and not tile.clamped
    assert tile.zoom_error == pytest.approx(required / 240)


@pytest.mark.parametrize("radius,near", [(1.0, 2.0), (5.0, 400.0), (2.0, 7.0), (1.0, 80.0)])
def test_tile_is_the_smallest_power_of_two_holding_the_cloud(radius, near):
    tile = choose_tile(radius, near, cols=4, rows=4, gutter=2)
    required = 1080 * radius / (near * math.tan(math.radians(30)))
    assert tile.cell & (tile.cell - 1) == 0
    assert tile.content >= required and tile.cell // 2 - 4 < required
    assert tile.content == tile.cell - 4


def test_tile_clamps_to_the_atlas_limit_and_records_the_zoom_error():
    tile = choose_tile(radius=10.0, near_distance=12.0, cols=32, rows=16, max_atlas=4096)
    assert tile.clamped and 32 * tile.cell <= 4096 and tile.cell == 128
    # 1080 px over the 60° field: the cloud spans 1080·R / (d·tan 30°) px; 128 − 2·8 delivered.
    required = 1080 * 10.0 / (12.0 * math.tan(math.radians(30)))
    assert tile.required_texels == pytest.approx(required)
    assert tile.zoom_error == pytest.approx(required / (128 - 2 * 8))
    assert tile.zoom_error > 1


def test_fixed_tile_records_its_zoom_error():
    tile = evaluate_tile(128, radius=1.0, gutter=4)
    assert tile.content == 120
    assert tile.zoom_error == pytest.approx(233.826859 / 120, rel=TOL.printed)


def test_bad_tile_inputs_are_user_errors():
    with pytest.raises(CloudbakeError):
        choose_tile(radius=0.0)
    with pytest.raises(CloudbakeError):
        choose_tile(radius=1.0, fov_deg=180.0)
    with pytest.raises(CloudbakeError):
        choose_tile(radius=1.0, cols=64, rows=64, max_atlas=512, gutter=8)


def test_written_down_answers_are_what_measuring_finds():
    """KNOWN_COVERAGE and KNOWN_CHOICES spare a default bake measuring them as it starts: each
    is measured again here (the search and the measurements, without the tables)."""
    from cloudbake.views import metrics

    for (name, convention, cols, rows, samples), (nearest, blend) in (
            metrics.KNOWN_COVERAGE.items()):
        layout = make_layout(name, (cols, rows), convention)
        assert metrics._angular_coverage(layout, samples) == nearest
        assert metrics._blend_coverage(layout, samples) == blend
    for arguments, side in metrics.KNOWN_CHOICES.items():
        name, convention = arguments[0], arguments[3]
        searched, achieved = metrics._search_grid(*arguments)
        assert (searched.cols, searched.rows) == (side, side)
        assert achieved == metrics.angular_coverage(make_layout(name, side, convention))
