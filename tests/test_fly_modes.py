"""fly/modes.py: what the direct mode decides each frame (clouds drawn, culled, split), and
the modes a renderer has (a split cloud's drawing: test_fly_objects.py)."""

from __future__ import annotations

import pytest

from cloudbake.fly.modes import DirectMode, FrameStats
from cloudbake.fly.render import FlyRenderer
from cloudbake.generate import sun
from cloudbake.shading.model import ModelParams
from tests.fly_views import FAR_Z, NEAR_Z, two_cloud_layer, view


@pytest.fixture
def layer(ctx):
    made = two_cloud_layer(ctx)
    yield made
    made.release()


def test_direct_draws_every_visible_cloud_and_splits_those_holding_an_object(layer):
    mode = DirectMode(layer)
    frame = mode.update(view((0.0, 0.0, 0.0)))
    # Both in view; the near one holds a shown object, the far one only a hidden one.
    assert frame.clouds == [0, 1]
    assert frame.stats == FrameStats(updates=2, screen_impostors=0, split_impostors=1,
                                     culled=0, texels_rendered=0)
    beyond = mode.update(view((0.0, 0.0, (NEAR_Z + FAR_Z) / 2)))
    assert beyond.clouds == [1] and beyond.stats.culled == 1 and beyond.stats.split_impostors == 0


def test_a_renderer_without_an_atlas_has_no_atlas_mode(ctx):
    made = FlyRenderer(ctx, [], [sun()], [], ModelParams(), 16, 16, 0.125)
    try:
        with pytest.raises(ValueError, match="without an atlas"):
            made.render(view((0.0, 0.0, 0.0)), "atlas")
        with pytest.raises(ValueError, match="unknown mode 'fast'"):
            made.render(view((0.0, 0.0, 0.0)), "fast")
    finally:
        made.release()
