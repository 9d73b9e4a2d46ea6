"""`--pack` planning: shelf packing, tile halving, refusals and cross-cloud bleeding (no GL)."""

from __future__ import annotations

import math
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli
from hypothesis import given, settings
from hypothesis import strategies as st

from cloudbake.atlas.layout import AtlasLayout, mip_chain
from cloudbake.atlas.pack import Block, fits, pack_within, shelf_pack
from cloudbake.config import resolve_options
from cloudbake.errors import CloudbakeError
from cloudbake.plan import plan_cloud, plan_pack
from cloudbake.tolerances import TOL
from cloudbake.usd.read import read_stage
from tests.clouds import rect_inside, rects_overlap

ROOT = Path(__file__).resolve().parent.parent
TWO_LIGHTS = ROOT / "examples" / "two_lights.usda"
#: At 4000 m on a 216 px screen the west cloud (radius 528 m) needs 49 px, more than a 64 px
#: cell's 48 px of content, and the east one (491 m) 46 px: the two clouds get different tiles.
OPTIONS = ["--frames", "3", "--near-distance", "4000", "--screen-height", "216"]
CLOUDS = ("cumulus_west", "cumulus_east")


def test_a_given_tile_over_max_atlas_fails_naming_the_clouds(tmp_path):
    out = tmp_path / "out"
    # Alone each 4 × 64 px block is 256 px, within the limit; side by side they are not.
    args = ["bake", str(TWO_LIGHTS), "-o", str(out), "--frames", "4", "--tile", "64",
            "--max-atlas", "256", "--pack"]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 1, result.output
    message = result.stderr.strip()
    assert len(message.splitlines()) == 1 and "Traceback" not in result.stderr
    for text in ("/World/cumulus_west", "/World/cumulus_east", "--max-atlas 256", "--pack"):
        assert text in message, text
    assert not out.exists()


def test_auto_tiles_are_halved_until_the_pack_fits():
    scene = read_stage(str(TWO_LIGHTS), None, None, 0.5)
    options = resolve_options(None, {"bake": {"frames": 3, "max_atlas": 384},
                                     "view": {"near_distance": 4000.0, "screen_height": 216}})
    alone = [plan_cloud(c, options) for c in scene.clouds]
    assert [p.tile.cell for p in alone] == [128, 64] and not any(p.tile.clamped for p in alone)
    plans, packing = plan_pack(scene.clouds, alone, options)
    assert max(packing.width, packing.height) <= 384
    west, east = plans
    assert west.tile.cell == 64 and west.tile.clamped and "--pack" in west.tile_reason
    # 216 px over the 60° field from 4000 m: the cloud spans 216·R / (4000·tan 30°) px.
    required = 216 * scene.clouds[0].bounding_sphere()[1] / (4000.0 * math.tan(math.radians(30)))
    assert west.tile.zoom_error == pytest.approx(required / (64 - 2 * 8))
    assert west.tile.zoom_error > 1.0 > alone[0].tile.zoom_error
    assert east == alone[1]  # the smaller cloud keeps its tile


_block_sizes = st.lists(
    st.tuples(st.integers(1, 5), st.integers(1, 5), st.sampled_from([8, 16, 32])),
    min_size=1, max_size=6)


@settings(max_examples=60, deadline=None)
@given(_block_sizes, st.randoms(use_true_random=False))
def test_shelf_packing_is_disjoint_aligned_and_order_free(sizes, shuffle):
    blocks = [Block(f"/c{i}", AtlasLayout(cols, rows, cell, cell // 8))
              for i, (cols, rows, cell) in enumerate(sizes)]
    packing = shelf_pack(blocks)
    shuffled = list(blocks)
    shuffle.shuffle(shuffled)
    assert shelf_pack(shuffled) == packing
    rects = {k: dict(zip("xywh", r, strict=True)) for k, r in packing.regions.items()}
    whole = {"x": 0, "y": 0, "w": packing.width, "h": packing.height}
    assert sorted(rects) == sorted(b.key for b in blocks)
    for block in blocks:
        rect = rects[block.key]
        assert (rect["w"], rect["h"]) == (block.width, block.height) and rect_inside(rect, whole)
        assert rect["x"] % block.atlas.cell == 0 and rect["y"] % block.atlas.cell == 0
    for a, b in combinations(rects.values(), 2):
        assert not rects_overlap(a, b)
    area = sum(b.width * b.height for b in blocks)
    assert packing.width * packing.height >= area


def _bilinear(image: np.ndarray, x: float, y: float, level: int) -> np.ndarray:
    """GL_LINEAR at a level-0 texel coordinate on mip `level`, clamp to edge."""
    h, w = image.shape[:2]
    tx, ty = x / 2**level - 0.5, y / 2**level - 0.5
    x0, y0 = int(np.floor(tx)), int(np.floor(ty))
    fx, fy = tx - x0, ty - y0
    value = np.zeros(image.shape[-1])
    for iy, wy in ((y0, 1 - fy), (y0 + 1, fy)):
        for ix, wx in ((x0, 1 - fx), (x0 + 1, fx)):
            if wx * wy > 0:
                value += wx * wy * image[min(max(iy, 0), h - 1), min(max(ix, 0), w - 1)]
    return value


def test_no_frame_bleeds_across_cloud_boundaries_at_declared_mips():
    # Blocks of different cells (32 px, 4 levels; 16 px, 3 levels), sorted to sit side by side.
    blocks = [Block("/a", AtlasLayout(3, 2, 32, 4)), Block("/b", AtlasLayout(3, 3, 16, 2)),
              Block("/c", AtlasLayout(1, 1, 16, 2))]
    packing = shelf_pack(blocks)
    rng = np.random.default_rng(5)
    image = np.zeros((packing.height, packing.width, 3))
    colours = {}
    for block in blocks:  # every cell filled edge to edge with its own colour
        x0, y0, _, _ = packing.regions[block.key]
        for row, col in block.atlas.cells():
            x, y, w, h = block.atlas.cell_rect(row, col)
            colours[block.key, row, col] = rng.uniform(0.1, 0.9, size=3)
            image[y0 + y : y0 + y + h, x0 + x : x0 + x + w] = colours[block.key, row, col]
    chain = mip_chain(image)
    for block in blocks:
        assert len(chain) > block.atlas.mip_levels - 1
        for level in range(block.atlas.mip_levels):
            for row, col in block.atlas.cells():
                x, y, w, h = packing.frame_rect(block.key, block.atlas, row, col)
                for sx in np.linspace(x, x + w, 7):
                    for sy in np.linspace(y, y + h, 7):
                        value = _bilinear(chain[level], sx, sy, level)
                        assert np.allclose(value, colours[block.key, row, col], atol=TOL.float64), (
                            block.key, level, row, col)


def test_plan_pack_refuses_clouds_that_cannot_shrink():
    scene = read_stage(str(TWO_LIGHTS), None, None, 0.5)
    # Alone: 4 × 16 px cells fill the 64 px limit; a halved 8 px cell has no room in its gutter.
    options = resolve_options(None, {"bake": {"frames": 4, "max_atlas": 64, "gutter": 4}})
    plans = [plan_cloud(cloud, options) for cloud in scene.clouds]
    assert [p.atlas.width for p in plans] == [64, 64]
    with pytest.raises(CloudbakeError, match="/World/cumulus_west.*/World/cumulus_east"):
        plan_pack(scene.clouds, plans, options)


def test_pack_within_halves_the_largest_cell_first():
    blocks = [Block("/b", AtlasLayout(2, 2, 32, 4)), Block("/a", AtlasLayout(2, 2, 64, 4))]
    kept, packing = pack_within(blocks, 128, shrink=False)
    assert kept == blocks and not fits(packing, 128)  # 128 + 64 texels do not fit in 128
    shrunk, packing = pack_within(blocks, 128, shrink=True)
    assert fits(packing, 128)
    assert [(b.key, b.atlas.cell) for b in shrunk] == [("/b", 32), ("/a", 32)]
    tight = [Block("/a", AtlasLayout(2, 2, 16, 4)), Block("/b", AtlasLayout(2, 2, 16, 4))]
    stuck, packing = pack_within(tight, 32, shrink=True)  # an 8 px cell has no content
    assert stuck == tight and not fits(packing, 32)


def test_the_largest_clouds_keep_their_tiles_longest():
    """Equal cells: the smaller cloud (more texels per metre of it) is halved first."""
    big, small = (Block("/a_big", AtlasLayout(2, 2, 256, 8), radius=275.0),
                  Block("/b_small", AtlasLayout(2, 2, 256, 8), radius=100.0))
    shrunk, packing = pack_within([big, small], 768, shrink=True)
    assert fits(packing, 768)
    assert [b.atlas.cell for b in shrunk] == [256, 128]
