"""fly/dynamic.py: the pool textures a dynamic frame captures into (one per cloud, two for a
split one, of the size the schedule asked for), kept while valid and given back."""

from __future__ import annotations

import pytest

from cloudbake.fly.dynamic import DynamicMode
from cloudbake.fly.schedule import CULL_RELEASE_FRAMES
from tests.fly_views import NEAR_Z, box_object, two_cloud_layer, view


@pytest.fixture
def layer(ctx):
    made = two_cloud_layer(ctx)
    yield made
    made.release()


def _frame(mode: DynamicMode, v):
    frame = mode.update(v)
    for index in frame.clouds:
        mode.draw(v, index)
    return frame


def test_a_first_frame_captures_each_cloud_at_its_asked_size(layer):
    mode = DynamicMode(layer, 0.125)
    try:
        frame = _frame(mode, view((0.0, 0.0, 0.0)))
        steps = mode._steps
        # The near cloud holds an object: split, a back and a front texture; the far one, one.
        assert set(mode.textures[0]) == {"back", "front"} and set(mode.textures[1]) == {"back"}
        sizes = {i: steps[i].capture.size for i in (0, 1)}
        for index, textures in enumerate(mode.textures):
            assert all(t.width == t.height == sizes[index] for t in textures.values())
        assert frame.stats.texels_rendered == 2 * sizes[0] ** 2 + sizes[1] ** 2
        assert frame.stats.updates == 2 and frame.stats.split_impostors == 1
        assert mode.pool.out == 3
    finally:
        mode.release()


def test_a_still_eye_reuses_the_textures_and_a_culled_cloud_gives_them_back(layer):
    # Every object hidden: no cloud is split (a split one re-renders at every move).
    layer.move_objects([box_object(o.path, o.position, visible=False) for o in layer.objects])
    mode = DynamicMode(layer, 0.125)
    try:
        v = view((0.0, 0.0, 0.0))
        _frame(mode, v)
        held = [dict(t) for t in mode.textures]
        again = _frame(mode, v)
        assert again.stats.updates == 0 and again.stats.texels_rendered == 0
        assert all(mode.textures[i][h] is held[i][h] for i in (0, 1) for h in held[i])
        away = view((0.0, 0.0, 0.0), (0.0, 0.0, 1.0))  # both culled
        for _ in range(CULL_RELEASE_FRAMES + 1):
            _frame(mode, away)
        assert mode.textures == [{}, {}] and mode.pool.out == 0
        assert mode.pool.made == 2  # given back to the pool, not freed and made again
    finally:
        mode.release()


@pytest.mark.parametrize("dtype, mipmaps, expected", [("f1", False, 4.0), ("f2", False, 8.0),
                                                      ("f1", True, 16.0 / 3.0)])
def test_bytes_per_texel_count_the_texel_format_and_its_mipmaps(layer, dtype, mipmaps,
                                                                 expected):
    mode = DynamicMode(layer, 0.125, impostor_dtype=dtype, mipmaps=mipmaps)
    try:
        assert mode.texture_bytes_per_texel == pytest.approx(expected)
        _frame(mode, view((0.0, 0.0, NEAR_Z + 300.0)))
        texture = mode.textures[0]["back"].texture
        assert texture.dtype == dtype
        # Bytes moderngl reports for level 0, against the texel count times the format's.
        assert len(texture.read()) == texture.width * texture.height * int(
            {"f1": 4, "f2": 8}[dtype])
    finally:
        mode.release()
