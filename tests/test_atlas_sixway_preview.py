"""The six-way sprite (examples/sixway_sprite.toml) and the preview of a six-way bake."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.images import read_image, srgb_encode
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.preview import GAP, VIEW_SIZE, _direction, _over, _sky, resample_linear
from cloudbake.atlas.relight import relight
from cloudbake.atlas.runtime import frame_image, frame_rects, reconstruct
from cloudbake.atlas.sixway import NEGATIVE, POSITIVE
from cloudbake.atlas.sixway_preview import compose_sixway_preview, preview_view, sun_directions
from cloudbake.scene import Light
from cloudbake.shading.frames import render_atlas
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.shading.sixway.render import render_sixway
from cloudbake.tolerances import TOL
from cloudbake.views.layouts import make_layout
from tests.clouds import cumulus_cloud, synthetic_manifest

ROOT = Path(__file__).resolve().parent.parent
PARAMS = ModelParams()


def test_the_example_sprite_is_one_camera_facing_frame(tmp_path):
    config = (ROOT / "examples" / "sixway_sprite.toml").read_text()
    small = tmp_path / "sprite.toml"
    small.write_text(config.replace("tile = 512", "tile = 64"))
    out = tmp_path / "sprite"
    result = CliRunner().invoke(cli, ["bake", str(ROOT / "examples" / "cumulus.usda"), "-o",
                                      str(out), "--config", str(small), "-q"])
    assert result.exit_code == 0, result.output
    folder = out / "cumulus"
    manifest = json.loads((folder / "atlas.json").read_text())
    assert manifest["meta"]["size"] == {"w": 64, "h": 64}
    (frame,) = manifest["cloudbake"]["frames"]
    assert frame["direction"] == [0.0, 0.0, 1.0] and frame["up"] == [0.0, 1.0, 0.0]
    positive = read_image(folder / "sixway_positive.png")
    negative = read_image(folder / "sixway_negative.png")
    assert positive.shape == negative.shape == (64, 64, 4)
    # Seen from +Z with Y up, the frame's right is +X: the light that arrives from +X lights
    # the positive map's red channel, the one from −X the negative map's (Unity's convention).
    exr = {n: read_image(folder / f"{n}.exr") for n in (POSITIVE, NEGATIVE)}
    from_right = relight(exr[POSITIVE], exr[NEGATIVE], manifest, [-1.0, 0.0, 0.0], frame=(0, 0),
                         ambient=0.0)
    content = {n: frame_image(image, frame_rects(manifest)[(0, 0)]) for n, image in exr.items()}
    assert np.allclose(from_right[..., 0], content[POSITIVE][..., 0], atol=TOL.float32)
    from_left = relight(exr[POSITIVE], exr[NEGATIVE], manifest, [1.0, 0.0, 0.0], frame=(0, 0),
                        ambient=0.0)
    assert np.allclose(from_left[..., 0], content[NEGATIVE][..., 0], atol=TOL.float32)


def cloudy_of(codes: np.ndarray) -> np.ndarray:
    """Where a panel shows the cloud rather than the bare sky."""
    return np.any(codes != np.rint(srgb_encode(_sky(VIEW_SIZE)) * 255.0), axis=-1)


def _panel(canvas: np.ndarray, k: int) -> np.ndarray:
    y, x = GAP + (k // 2) * (VIEW_SIZE + GAP), GAP + (k % 2) * (VIEW_SIZE + GAP)
    return canvas[y : y + VIEW_SIZE, x : x + VIEW_SIZE, :3].astype(np.float64)


def test_the_preview_shows_one_view_under_four_suns_as_plain_bakes_would(ctx):
    cloud = cumulus_cloud(300, seed=4)
    layout = make_layout("octahedral", 4)
    atlas = AtlasLayout(4, 4, 32, 4)
    manifest = synthetic_manifest(layout, atlas)
    maps = render_sixway(ctx, cloud, PARAMS, layout, atlas, route="exact")
    preview = compose_sixway_preview(maps[POSITIVE], maps[NEGATIVE], manifest)
    azimuth, elevation = preview_view(manifest)
    view = _direction(azimuth, elevation)
    panels = [_panel(preview, k) for k in range(4)]
    plain_codes = []
    for sun in sun_directions(azimuth):
        light = Light("sun", "", sun, np.ones(3))
        plain = render_atlas(ctx, cloud, [light], shade(ctx, cloud, [light], PARAMS).lit,
                             PARAMS, layout, atlas)
        expected = _over(resample_linear(reconstruct(plain, manifest, view), VIEW_SIZE),
                         _sky(VIEW_SIZE))
        plain_codes.append(np.rint(srgb_encode(expected) * 255.0))
    cloudy = cloudy_of(plain_codes[0])
    for k, panel in enumerate(panels):
        errors = [float(np.abs(panel - codes)[cloudy].mean()) for codes in plain_codes]
        # Each panel is its own sun's plain bake, to the six-way formula's error (measured
        # ≤ 0.55 of an 8-bit code on average), and far from the other suns' (≥ 2.5 measured).
        assert errors[k] < 1.2, errors
        assert errors[k] < 0.5 * min(e for j, e in enumerate(errors) if j != k), errors
