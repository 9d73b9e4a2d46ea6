"""What a bake plans per cloud before any GL: frames, tile (Harris's zoom rule) and refusals.

The tile's oracle is the projection worked out here: a bounding sphere of radius R at distance d
spans H·R / (d·tan(fov/2)) pixels of an H-pixel screen (spec/impostors.md, "tile resolution");
the cell is the next power of two whose content (cell − 2·gutter) holds it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.config import BakeOptions, ViewOptions
from cloudbake.errors import CloudbakeError
from cloudbake.plan import describe_plan, plan_cloud
from cloudbake.scene import Cloud

BALL = Cloud.from_arrays("ball", np.zeros((1, 3)), 10.0, path="/World/ball")


def _projected(radius: float, distance: float, height: int, fov_deg: float) -> float:
    return height * radius / (distance * math.tan(math.radians(fov_deg) / 2))


def test_given_frames_and_tile_are_used_as_given():
    plan = plan_cloud(BALL, BakeOptions(frames=4, tile=32))
    assert (plan.layout.name, plan.layout.cols, plan.layout.rows) == ("hemi-octahedral", 4, 4)
    assert (plan.atlas.width, plan.atlas.height, plan.tile.cell) == (128, 128, 32)
    assert plan.frames_reason == "grid given by --frames"
    assert plan.tile_reason.startswith("tile given by --tile")


def test_auto_tile_follows_harris_zoom_rule_at_eight_radii():
    plan = plan_cloud(BALL, BakeOptions(frames=4))
    required = _projected(10.0, 80.0, 1080, 60.0)  # 233.8 px
    assert plan.tile.required_texels == pytest.approx(required, rel=1e-9)
    assert (plan.tile.cell, plan.tile.content) == (256, 240)  # 240 ≥ 233.8 > 112 of 128
    assert not plan.tile.clamped


def test_auto_tile_is_sized_by_the_view_the_user_declares():
    options = BakeOptions(frames=4, view=ViewOptions(near_distance=400.0, screen_height=720,
                                                     fov=40.0))
    plan = plan_cloud(BALL, options)
    required = _projected(10.0, 400.0, 720, 40.0)  # 49.5 px: content 48 of 64 is too small
    assert plan.tile.required_texels == pytest.approx(required, rel=1e-9)
    assert plan.tile.cell == 128 and plan.tile.content >= required > 64 - 16


def test_the_atlas_limit_halves_an_auto_tile_and_records_the_zoom_error():
    plan = plan_cloud(BALL, BakeOptions(frames=16, max_atlas=2048))
    assert plan.tile.cell == 128 and plan.tile.clamped
    assert plan.tile.zoom_error == pytest.approx(plan.tile.required_texels / 112)
    assert "halved to fit the 2048 px atlas limit" in plan.tile_reason


def test_frames_auto_meets_the_tolerance():
    plan = plan_cloud(BALL, BakeOptions(angle_tolerance=12.0, tile=32))
    assert plan.coverage.nearest_deg <= 12.0
    assert plan.frames_reason == "the smallest grid within the tolerance"


@pytest.mark.parametrize("k", [0, True, 1.5, "2"])
def test_a_bad_supersample_is_refused_naming_the_prim(k):
    with pytest.raises(CloudbakeError, match=r"^/World/ball: --supersample must be a whole"):
        plan_cloud(BALL, BakeOptions(frames=4, tile=32, supersample=k))


def test_a_given_tile_over_the_limit_and_a_supersample_over_it_are_refused():
    with pytest.raises(CloudbakeError, match=r"8×8 grid of 512 px tiles is 4096×4096, over "
                                             r"--max-atlas 2048"):
        plan_cloud(BALL, BakeOptions(frames=8, tile=512, max_atlas=2048))
    with pytest.raises(CloudbakeError, match=r"--supersample 4 renders the 1024×1024 atlas at "
                                             r"4096×4096"):
        plan_cloud(BALL, BakeOptions(frames=8, tile=128, max_atlas=2048, supersample=4))


def test_the_plan_in_one_line():
    options = BakeOptions(frames=4, tile=32)
    line = describe_plan(BALL, plan_cloud(BALL, options), options)
    assert line.startswith("/World/ball: hemi-octahedral 4×4 frames (grid given by --frames;")
    assert "tile 32 px" in line and "light pass exact" in line
