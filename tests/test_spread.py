"""The spread map (`--maps spread`, atlas/depth.spread_map) and volumetric parallax
(atlas/parallax.marched, `reconstruct(..., spread=)`): the map against the numpy transmittance
oracle's weighted second moment, the march against its own limits (a frame seen from its own
direction is the frame; a view gains over the fixed point), stable where frames are thin, at
the poles and the rim; and the bake's files, manifest, report and refusals (README,
"Volumetric parallax")."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.depth import spread_map
from cloudbake.atlas.images import read_image
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.manifest import unpack_manifest
from cloudbake.atlas.parallax import OPAQUE, erf
from cloudbake.atlas.runtime import reconstruct
from cloudbake.config import BakeOptions
from cloudbake.generate import generate
from cloudbake.gl.context import shared_context
from cloudbake.plan import plan_cloud
from cloudbake.reconstruction import reconstruction_error
from cloudbake.records import cloud_manifest
from cloudbake.reference.transmittance import alpha_depth_and_squares_image
from cloudbake.scene import Cloud, Scene
from cloudbake.shading.frames import frame_ups, render_atlas_and_half
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.textures.formats import FORMATS, ONE_CHANNEL, texture_bytes
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up
from tests.clouds import random_directions

ROOT = Path(__file__).resolve().parent.parent
FRONT = np.array([0.0, 0.0, 1.0])
SOLID = 0.05  #: texels compared as spreads (below, the sums are compared)


def test_erf_is_abramowitz_and_stegun_within_its_bound():
    x = np.linspace(-6.0, 6.0, 2001)
    want = np.array([math.erf(v) for v in x])
    assert np.abs(erf(x) - want).max() <= 1.5e-7
    assert erf(np.array([0.0]))[0] == pytest.approx(0.0, abs=1.5e-7)


def test_two_splats_spread_as_their_weights_say():
    params = ModelParams(splat_peak=0.6)
    cloud = Cloud.from_arrays("two", [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]], [1.0, 1.0])
    alpha, weighted, squares = alpha_depth_and_squares_image(cloud, params, FRONT,
                                                             frame_up(FRONT), 9)
    centre, radius = cloud.bounding_sphere()
    z1, z2 = (1.0 - centre[2]) / radius, (-1.0 - centre[2]) / radius
    s = alpha[4, 4] and 1.0 - math.sqrt(1.0 - alpha[4, 4])  # both splats alike: 1−(1−s)²
    w1, w2 = s, s * (1.0 - s)  # the front splat, then the back one behind it
    mean = weighted[4, 4] / alpha[4, 4]
    variance = squares[4, 4] / alpha[4, 4] - mean ** 2
    assert variance == pytest.approx(w1 * w2 * (z1 - z2) ** 2 / (w1 + w2) ** 2, rel=1e-9)


@pytest.fixture(scope="module")
def baked():
    ctx = shared_context()
    clouds, lights = generate("cumulus", 3, 300)
    cloud = clouds[0]
    options = BakeOptions(frames=3, tile=48, layout="octahedral", maps=("depth", "spread"))
    plan = plan_cloud(cloud, options)
    shaded = shade(ctx, cloud, lights, options.model)
    image, _, maps = render_atlas_and_half(ctx, cloud, lights, shaded.eye_lit, options.model,
                                           plan.layout, plan.atlas, depth=True, spread=True)
    return cloud, lights, shaded, options, plan, image, maps


def test_spread_map_is_the_oracles_weighted_deviation(baked):
    cloud, _, _, options, plan, image, maps = baked
    directions, ups = plan.layout.frame_directions(), frame_ups(plan.layout)
    for row, col in plan.atlas.cells():
        x, y, w, h = plan.atlas.content_rect(row, col)
        alpha, weighted, squares = alpha_depth_and_squares_image(
            cloud, options.model, directions[row, col], ups[row, col], w)
        spread = maps[y:y + h, x:x + w, 1]
        solid = alpha > SOLID
        assert solid.sum() > 100
        mean = weighted / np.where(solid, alpha, 1.0)
        want = np.sqrt(np.maximum(squares / np.where(solid, alpha, 1.0) - mean ** 2, 0.0))
        # A deviation of sums each within eye_pass_atol: √ of a variance off by ~3·atol/SOLID.
        np.testing.assert_allclose(spread[solid], want[solid],
                                   atol=math.sqrt(3 * TOL.eye_pass_atol / SOLID))
        assert np.median(np.abs(spread[solid] - want[solid])) < 1e-3


def test_spread_changes_neither_the_colour_nor_the_depth(ctx, baked):
    cloud, lights, shaded, options, plan, image, maps = baked
    alone, _, depth = render_atlas_and_half(ctx, cloud, lights, shaded.eye_lit, options.model,
                                            plan.layout, plan.atlas, depth=True)
    assert np.array_equal(alone, image)
    assert np.array_equal(depth, maps[..., 0])
    assert np.isfinite(maps).all() and maps[..., 1].min() >= 0.0 and maps[..., 1].max() <= 1.0


def test_empty_texels_take_their_own_cells_spreads():
    atlas = AtlasLayout(2, 1, 8, 1)
    alpha = np.zeros((8, 16), dtype=np.float32)
    depth = np.zeros_like(alpha)
    squares = np.zeros_like(alpha)
    alpha[3, 2], depth[3, 2], squares[3, 2] = 0.5, 0.1, 0.5 * (0.1 ** 2 + 0.3 ** 2)
    alpha[4, 12], depth[4, 12], squares[4, 12] = 0.8, -0.2, 0.8 * 0.2 ** 2  # one depth: σ 0
    spread = spread_map(squares, depth, alpha, atlas)
    np.testing.assert_allclose(spread[:, :8], 0.3, atol=1e-6)
    # One depth: σ 0 but for float32's rounding of the squares (√ of ~1e-9), everywhere alike.
    assert np.all(spread[:, 8:] < 1e-4) and np.all(spread[:, 8:] == spread[4, 12])


def _manifest(cloud: Cloud, lights, options: BakeOptions, plan) -> dict:
    return cloud_manifest(cloud, plan, Scene(source="t", clouds=[cloud], lights=lights), options)


def test_a_frame_seen_from_its_own_direction_is_the_frame(baked):
    cloud, lights, _, options, plan, image, maps = baked
    manifest = _manifest(cloud, lights, options, plan)
    for record in manifest["cloudbake"]["frames"][:4]:
        d = np.asarray(record["direction"], dtype=np.float64)
        plain = reconstruct(image, manifest, d)
        volume = reconstruct(image, manifest, d, depth=maps[..., 0], spread=maps[..., 1])
        # Every step reads the one texel and the shares of its τ sum to 1, so the march
        # composites the texel back to itself: exactly, but where alpha is over OPAQUE.
        dense = plain[..., 3] > OPAQUE
        np.testing.assert_allclose(volume[~dense], plain[~dense], atol=TOL.eye_pass_atol)
        np.testing.assert_allclose(volume[dense], plain[dense], atol=1.0 - OPAQUE)


@pytest.mark.parametrize("kind", ["cumulus", "stratus"])
def test_volumetric_parallax_beats_the_fixed_point(ctx, kind):
    clouds, lights = generate(kind, 0, 800)
    cloud = clouds[0]
    options = BakeOptions(frames=6, tile=64, maps=("depth", "spread"))
    plan = plan_cloud(cloud, options)
    shaded = shade(ctx, cloud, lights, options.model)
    image, _, maps = render_atlas_and_half(ctx, cloud, lights, shaded.eye_lit, options.model,
                                           plan.layout, plan.atlas, depth=True, spread=True)
    measured = reconstruction_error(ctx, cloud, lights, shaded.eye_lit, options.model,
                                    plan.layout, image, maps[..., 0],
                                    _manifest(cloud, lights, options, plan), every=1,
                                    spread=maps[..., 1])
    assert measured["volumetric_alpha_rel_rms"] < 0.9 * measured["parallax_alpha_rel_rms"]
    assert measured["volumetric_rel_rms"] < 0.9 * measured["parallax_rel_rms"]


def test_the_march_is_stable_at_poles_rim_and_wisps(ctx):
    # A wisp: few, small, faint puffs, most texels empty; views at the poles, the horizon
    # (hemi-octahedral rim) and random ones.
    clouds, lights = generate("cumulus", 2, 40)
    cloud = clouds[0]
    cloud = Cloud.from_arrays("wisp", cloud.positions, cloud.radii * 0.3,
                              opacity=np.full(len(cloud), 0.2))
    options = BakeOptions(frames=4, tile=32, maps=("depth", "spread"))
    plan = plan_cloud(cloud, options)
    shaded = shade(ctx, cloud, lights, options.model)
    image, _, maps = render_atlas_and_half(ctx, cloud, lights, shaded.eye_lit, options.model,
                                           plan.layout, plan.atlas, depth=True, spread=True)
    assert (image[..., 3] > 0.5 / 255).mean() < 0.5
    manifest = _manifest(cloud, lights, options, plan)
    views = [np.array([0.0, 1.0, 0.0]), np.array([1.0, 1e-4, 0.0]), np.array([0.0, 0.0, 1.0]),
             *random_directions(6, seed=4)]
    for d in views:
        d = np.asarray(d, dtype=np.float64) / np.linalg.norm(d)
        volume = reconstruct(image, manifest, d, depth=maps[..., 0], spread=maps[..., 1])
        assert np.isfinite(volume).all()
        assert volume[..., 3].min() >= 0.0 and volume[..., 3].max() <= 1.0
        assert volume[..., :3].min() >= 0.0
        # Premultiplied: no colour without alpha beyond the straight colours it came from.
        assert np.all(volume[..., :3] <= volume[..., 3:] * image[..., :3].max()
                      / max(image[..., 3][image[..., 3] > 0.5 / 255].min(), 1e-6) + 1e-6)


def test_reconstruct_refuses_a_spread_atlas_of_another_size(baked):
    cloud, lights, _, options, plan, image, maps = baked
    manifest = _manifest(cloud, lights, options, plan)
    with pytest.raises(ValueError, match="spread atlas"):
        reconstruct(image, manifest, FRONT, depth=maps[..., 0], spread=maps[:-1, :, 1])


# --- the bake ------------------------------------------------------------------------------

SMALL = ["--frames", "3", "--tile", "32", "-q"]


def _bake(out: Path, *extra: str):
    return CliRunner().invoke(cli, ["bake", str(ROOT / "examples" / "cumulus.usda"), "-o",
                                    str(out), *SMALL, *extra])


@pytest.fixture(scope="module")
def spread_bake(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("spread") / "out"
    result = _bake(out, "--maps", "depth,spread")
    assert result.exit_code == 0, result.output
    return out


def test_the_bake_writes_declares_and_measures_the_spread(spread_bake, validate_outputs):
    validate_outputs(spread_bake)
    folder = next(p for p in spread_bake.iterdir() if p.is_dir())
    manifest = json.loads((folder / "atlas.json").read_text())
    section = manifest["cloudbake"]["maps"]["spread"]
    assert set(section["images"]) == {"spread.exr", "spread.png"}
    exr = read_image(folder / "spread.exr")[..., 0]
    png = read_image(folder / "spread.png")[..., 0]
    atlas = read_image(folder / "atlas.exr")
    assert exr.shape == atlas.shape[:2] and png.shape == exr.shape
    assert exr.min() >= 0.0 and exr.max() <= 1.0 and exr.max() > 0.01
    np.testing.assert_allclose(png, exr, atol=1e-3)  # half against 16-bit codes
    report = json.loads((spread_bake / "report.json").read_text())
    measured = report["clouds"][0]["reconstruction"]
    assert 0.0 < measured["volumetric_alpha_rel_rms"] < measured["parallax_alpha_rel_rms"]
    vram = report["clouds"][0]["vram"]
    w, h = atlas.shape[1], atlas.shape[0]
    assert vram["png"] > 4 * w * h + 2 * 2 * w * h  # RGBA8 + R16 depth + R16 spread, level 0


def test_the_spread_bake_is_deterministic_and_leaves_the_rest_alone(spread_bake, tmp_path):
    again = tmp_path / "again"
    assert _bake(again, "--maps", "depth,spread").exit_code == 0
    depth_only = tmp_path / "depth"
    assert _bake(depth_only, "--maps", "depth").exit_code == 0
    folder = next(p for p in spread_bake.iterdir() if p.is_dir()).name
    for name in ("spread.exr", "spread.png", "depth.exr", "atlas.png", "atlas.exr"):
        assert (spread_bake / folder / name).read_bytes() == (again / folder / name).read_bytes()
    for name in ("depth.exr", "depth.png", "atlas.png", "atlas.exr", "preview.png"):
        assert ((spread_bake / folder / name).read_bytes()
                == (depth_only / folder / name).read_bytes()), name


@pytest.mark.parametrize(("extra", "words"), [
    (["--maps", "spread"], "--maps depth,spread"),
])
def test_spread_refusals_name_the_reason(tmp_path, extra, words):
    result = _bake(tmp_path / "out", *extra)
    assert result.exit_code == 1, result.output
    assert words in result.output
    assert not (tmp_path / "out").exists()


def test_an_unknown_map_is_a_usage_error(tmp_path):
    result = _bake(tmp_path / "out", "--maps", "depth,thickness")
    assert result.exit_code == 2 and "spread" in result.output


def test_packed_spread_holds_each_clouds_spread_in_its_region(tmp_path, validate_outputs):
    stage = ROOT / "examples" / "two_lights.usda"
    runner = CliRunner()
    packed, alone = tmp_path / "packed", tmp_path / "alone"
    for out, extra in ((packed, ["--pack"]), (alone, [])):
        result = runner.invoke(cli, ["bake", str(stage), "-o", str(out), *SMALL, *extra,
                                     "--maps", "depth,spread"], catch_exceptions=False)
        assert result.exit_code == 0, result.output
    report = validate_outputs(packed)
    image = read_image(packed / "spread.exr")
    manifest = json.loads((packed / "atlas.json").read_text())
    for cloud in report["clouds"]:
        r = cloud["region"]
        own = read_image(alone / cloud["name"] / "spread.exr")
        assert own.max() > 0.01
        np.testing.assert_array_equal(image[r["y"]:r["y"] + r["h"], r["x"]:r["x"] + r["w"]], own)
        assert "spread" in unpack_manifest(manifest, cloud["name"])["cloudbake"]["maps"]


def test_spread_textures_are_bc4_of_the_spread_map(tmp_path):
    """--texture: spread.dds / spread.ktx2 beside depth's, BC4 UNORM of the spread itself,
    decoded by texture2ddecoder against spread.exr (within what BC4 leaves, as the depth
    map's test bounds it: tests/test_textures_depth.py)."""
    decoder = pytest.importorskip("texture2ddecoder", reason="texture2ddecoder not installed")
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["bake", str(ROOT / "examples" / "cumulus.usda"), "-o",
                                      str(out), "--frames", "4", "--tile", "64", "-q", "--maps",
                                      "depth,spread", "--texture", "dds-bc7"])
    assert result.exit_code == 0, result.output
    folder = out / "cumulus"
    files = json.loads((folder / "atlas.json").read_text())["cloudbake"]["textures"]["files"]
    assert files["spread.dds"]["block"] == "BC4_UNORM"
    assert "spread" in files["spread.dds"]["encoding"] and (folder / "depth.dds").is_file()
    spread = read_image(folder / "spread.exr")[..., 0].astype(np.float64)
    h, w = spread.shape
    data = (folder / "spread.dds").read_bytes()[148 : 148 + (w // 4) * (h // 4) * 8]
    got = np.frombuffer(decoder.decode_bc4(data, w, h), dtype=np.uint8).reshape(h, w, 4)[..., 2]
    want = np.clip(spread, 0.0, 1.0)

    def blocks(a):
        return a.reshape(h // 4, 4, w // 4, 4).transpose(0, 2, 1, 3).reshape(h // 4, w // 4, 16)

    span = np.ptp(blocks(want), axis=-1)
    error = np.abs(blocks(got / 255.0) - blocks(want)).max(axis=-1)
    assert np.all(error <= 2 * span / 14 + 2 / 255)
    assert span.max() > 0.02
    report = json.loads((out / "report.json").read_text())
    # Video memory counts the spread map as the depth map: BC7 colour + two BC4 chains.
    colour = texture_bytes(FORMATS["dds-bc7"], w, h)
    one = texture_bytes(ONE_CHANNEL["dds-bc7"], w, h)
    assert report["clouds"][0]["vram"]["dds-bc7"] == colour + 2 * one
