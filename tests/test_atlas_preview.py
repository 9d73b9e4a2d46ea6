"""Preview: views over the sky beside the contact sheet, deterministic 8-bit output."""

from __future__ import annotations

import numpy as np

from cloudbake.atlas.images import read_image, srgb_encode
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.preview import GAP, VIEW_SIZE, compose_preview, write_preview
from cloudbake.views.layouts import make_layout
from tests.clouds import synthetic_manifest


def _bake(opaque: bool):
    """A 4 × 4 hemi-octahedral atlas: a disc per frame (opaque) or nothing at all."""
    layout = make_layout("hemi-octahedral", 4)
    atlas = AtlasLayout(4, 4, cell=64, gutter=4)
    image = np.zeros((atlas.height, atlas.width, 4), dtype=np.float32)
    if opaque:
        yy, xx = np.mgrid[0:56, 0:56]
        disc = (np.hypot(xx - 27.5, yy - 27.5) < 20).astype(np.float32)
        for row, col in atlas.cells():
            x, y, w, h = atlas.content_rect(row, col)
            image[y : y + h, x : x + w] = disc[..., None] * [0.9, 0.9, 0.9, 1.0]
    manifest = synthetic_manifest(layout, atlas)
    return image, manifest


def test_empty_atlas_shows_the_bare_sky_in_every_view():
    image, manifest = _bake(opaque=False)
    preview = compose_preview(image, manifest)
    assert preview.dtype == np.uint8 and preview.shape[2] == 4 and np.all(preview[..., 3] == 255)
    view = preview[GAP : GAP + VIEW_SIZE, GAP : GAP + VIEW_SIZE, :3].astype(float)
    assert np.all(view[:, 0] == view[:, -1])  # a vertical gradient only
    assert view[0, 0, 2] > view[0, 0, 0] and view[-1, 0, 0] > view[0, 0, 0]  # blue → pale


def test_opaque_cloud_covers_the_sky_and_fills_the_sheet(tmp_path):
    image, manifest = _bake(opaque=True)
    preview = compose_preview(image, manifest)
    centre = preview[GAP + VIEW_SIZE // 2, GAP + VIEW_SIZE // 2, :3]
    assert np.all(centre == np.rint(srgb_encode(0.9) * 255))  # the disc, not the sky
    x0 = GAP + 3 * (VIEW_SIZE + GAP)
    sheet = preview[GAP : GAP + 256, x0 : x0 + 256, :3]  # the 256² atlas fits unscaled
    cloud = np.all(sheet == np.rint(srgb_encode(0.9) * 255), axis=-1)
    assert cloud.sum() == np.count_nonzero(image[..., 3] == 1.0)
    write_preview(tmp_path / "preview.png", image, manifest)
    stored = np.rint(read_image(tmp_path / "preview.png") * 255).astype(np.uint8)
    assert np.array_equal(stored, preview)
    assert np.array_equal(compose_preview(image, manifest), preview)
