"""`cloudbake view --texture`: the page draws the bake's GPU textures through three.js's own
loaders (KTX2Loader with its Basis transcoder, DDSLoader) in headless Chromium.

Oracles: the GL calls the page makes (the internal format it allocates, recorded by a wrapper
around WebGL2's texStorage2D that forwards every call); the numpy reference runtime
(`runtime.reconstruct`) over the texture's level 0 as decoded by texture2ddecoder (for UASTC
after three.js's Basis transcoder turned it into the BC7 blocks this GPU is given); and the
PNG page, within a bound made of the texture's own measured error.

SwiftShader (Chromium's software WebGL here) has EXT_texture_compression_bptc and
WEBGL_compressed_texture_astc (LDR), so every format is drawn; a browser without one is made
by hiding that extension from the page (a wrapper over getExtension / getSupportedExtensions).
"""

from __future__ import annotations

import json
import math
from contextlib import contextmanager

import numpy as np
import pytest

from cloudbake.atlas.images import read_image, srgb_decode
from cloudbake.atlas.runtime import reconstruct
from cloudbake.textures.formats import FORMATS, texture_file
from cloudbake.textures.ktx2 import read_levels
from cloudbake.tolerances import TOL
from cloudbake.view.app import prepare, served_page
from tests.clouds import random_directions
from tests.texture_readers import basis_transcode, decode_blocks
from tests.view_page import linear_premultiplied, require_browser, tiny_bake

# slow: headless Chromium
pytestmark = pytest.mark.slow

NAMES = ("ktx2-bc7", "dds-bc7", "ktx2-astc", "ktx2-uastc")
VIEWS = 8
#: WebGL's internal formats of the sRGB colour atlas (EXT_texture_compression_bptc,
#: WEBGL_compressed_texture_astc); UASTC is transcoded to BC7 where BPTC is there.
INTERNAL = {"ktx2-bc7": 0x8E8D, "dds-bc7": 0x8E8D, "ktx2-astc": 0x93D4, "ktx2-uastc": 0x8E8D}

SPY = """
window.__storage = [];
const storage = WebGL2RenderingContext.prototype.texStorage2D;
WebGL2RenderingContext.prototype.texStorage2D = function (target, levels, format, w, h) {
  window.__storage.push({ levels, format, w, h });
  return storage.call(this, target, levels, format, w, h);
};
"""
HIDE = """
const hidden = %s;
for (const proto of [WebGLRenderingContext.prototype, WebGL2RenderingContext.prototype]) {
  const get = proto.getExtension, list = proto.getSupportedExtensions;
  proto.getExtension = function (name) {
    return hidden.includes(name) ? null : get.call(this, name);
  };
  proto.getSupportedExtensions = function () {
    return list.call(this).filter((n) => !hidden.includes(n));
  };
}
"""


@pytest.fixture(scope="module")
def bake(tmp_path_factory):
    require_browser()
    folder = tiny_bake(tmp_path_factory.mktemp("view-textures"), texture=list(NAMES),
                       maps=[])  # the colour textures alone (depth: test_view_conformance)
    path = folder / "cumulus" / "atlas.json"
    return folder, path, json.loads(path.read_text())


@contextmanager
def _page(folder, texture, init=""):
    """The page over `folder` drawn from `texture`, with `init` run before its scripts."""
    with served_page(prepare(folder, texture=texture), "?still=1", (320, 240),
                     wait=False) as page:
        page.page.add_init_script(SPY + init)
        page.page.reload()
        page.page.wait_for_function("() => window.cloudbake && window.cloudbake.state "
                                    "!== 'loading'", timeout=120_000)
        yield page


def _probes(page, directions) -> list[np.ndarray]:
    out = []
    for d in directions:
        got = page.page.evaluate("([d]) => window.cloudbake.probe(0, d)", [d.tolist()])
        n = got["size"]
        out.append(np.asarray(got["pixels"], dtype=np.float64).reshape(n, n, 4))
    return out


def _decoded(folder, name, tmp_path) -> np.ndarray:
    """Level 0 of the colour texture as the GPU is given it, decoded by texture2ddecoder:
    linear premultiplied RGBA (float64)."""
    fmt = FORMATS[name]
    path = folder / "cumulus" / texture_file("atlas", fmt)
    data = path.read_bytes()
    manifest = json.loads((folder / "cumulus" / "atlas.json").read_text())
    w, h = manifest["meta"]["size"]["w"], manifest["meta"]["size"]["h"]
    if fmt.codec == "uastc":
        blocks, _ = basis_transcode(path, 0, tmp_path, bc7=True)
        codes = decode_blocks("bc7", blocks, w, h)
    elif fmt.container == "dds":
        codes = decode_blocks("bc7", data[148: 148 + w * h], w, h)  # level 0: 1 B a texel
    else:
        codes = decode_blocks(fmt.codec, read_levels(data)[0], w, h)
    stored = codes.astype(np.float64) / 255.0
    return np.concatenate([srgb_decode(stored[..., :3]), stored[..., 3:]], axis=-1)


def _rms(a, b) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


@pytest.mark.parametrize("name", NAMES)
def test_the_page_draws_the_texture_through_three_loaders(bake, name, tmp_path):
    folder, path, manifest = bake
    textures = manifest["cloudbake"]["textures"]
    size = manifest["meta"]["size"]
    directions = random_directions(VIEWS, seed=3, upper=False)
    with _page(folder, name) as page:
        assert page.state()["state"] == "ready", page.state()
        (loaded,) = page.page.evaluate("() => window.cloudbake.textures")
        storage = page.page.evaluate("() => window.__storage")
        drawn = _probes(page, directions)
        assert not page.errors, page.errors
    assert loaded["url"].endswith(texture_file("atlas", FORMATS[name]))
    assert loaded["loader"] == ("DDSLoader" if name.startswith("dds") else "KTX2Loader")
    assert loaded["levels"] == textures["clean_levels"]
    # The atlas was allocated in its block format, only its clean levels (textures.sampler).
    atlas_calls = [c for c in storage if (c["w"], c["h"]) == (size["w"], size["h"])]
    assert atlas_calls == [{"levels": textures["clean_levels"], "format": INTERNAL[name],
                            "w": size["w"], "h": size["h"]}]

    decoded = _decoded(folder, name, tmp_path)
    png = linear_premultiplied(path.parent / "atlas.png", "straight")
    # |R(t) − R(p)| ≤ R(|t − p|) pixel by pixel (reconstruct's weights are ≥ 0 and sum to 1):
    # the texture's own measured error, carried through the same blend, bounds the change.
    difference = np.abs(decoded - png)
    content = png[..., 3] > 0
    psnr = -20.0 * math.log10(_rms(decoded[content], png[content]))
    worst = (0.0, 0.0, 0.0)
    for d, image in zip(directions, drawn, strict=True):
        from_blocks = reconstruct(decoded, manifest, d)
        from_png = reconstruct(png, manifest, d)
        bound = float(np.sqrt(np.mean(reconstruct(difference, manifest, d) ** 2)))
        assert image.shape == from_blocks.shape
        assert np.abs(from_png).max() > 0.05  # the view shows something
        # Drawn from the blocks: as close to them as the PNG page is to the PNG.
        assert _rms(image, from_blocks) <= TOL.view_rms
        assert _rms(image, from_png) <= bound + TOL.view_rms
        worst = max(worst, (_rms(image, from_png), bound, _rms(image, from_blocks)))
    print(f"{name}: level 0 against atlas.png {psnr:.1f} dB (linear premultiplied, content); "
          f"page vs PNG RMS {worst[0]:.2e} ≤ bound {worst[1]:.2e}; vs blocks {worst[2]:.2e}")


def test_a_browser_without_bptc_cannot_draw_bc7_and_auto_takes_astc(bake):
    folder = bake[0]
    hide = HIDE % json.dumps(["EXT_texture_compression_bptc"])
    with _page(folder, "ktx2-bc7", hide) as page:
        state = page.state()
    assert state["state"] == "error"
    assert "\n" not in state["error"]
    assert all(w in state["error"] for w in ("ktx2-bc7", "EXT_texture_compression_bptc",
                                             "atlas.ktx2")), state["error"]
    with _page(folder, "auto", hide) as page:
        assert page.state()["state"] == "ready", page.state()
        (loaded,) = page.page.evaluate("() => window.cloudbake.textures")
    assert loaded["name"] == "ktx2-astc"


def test_auto_takes_bc7_where_the_browser_has_it(bake):
    with _page(bake[0], "auto") as page:
        (loaded,) = page.page.evaluate("() => window.cloudbake.textures")
    assert (loaded["name"], loaded["loader"]) == ("ktx2-bc7", "KTX2Loader")


def test_screenshot_from_a_texture_says_what_it_loaded(bake, tmp_path):
    from click.testing import CliRunner
    from cloudbake.cli.main import cli

    out = tmp_path / "view.png"
    result = CliRunner().invoke(cli, ["view", str(bake[0]), "--texture", "ktx2-uastc",
                                      "--screenshot", str(out), "--eye", "0,1000,4000",
                                      "--target", "0,1000,0", "--size", "160x90", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert [(t["name"], t["loader"]) for t in report["textures"]] == [("ktx2-uastc", "KTX2Loader")]
    assert out.is_file()


@pytest.mark.parametrize("name", ["ktx2-bc7", "dds-bc7"])
def test_six_way_textures_are_relit_as_relight_over_their_blocks(tmp_path_factory, tmp_path,
                                                                 name):
    """A six-way bake drawn from its textures: the maps' level 0 decoded by texture2ddecoder
    (linear, premultiplied as written) relit by `relight()` is what the page shows."""
    from cloudbake.atlas.relight import relight
    from tests.test_view_sixway import COLOUR, _exposed, _probe, _set_sun
    from tests.view_page import towards_sun

    folder = tiny_bake(tmp_path_factory.mktemp("sixway-textures"), maps=["six-way"],
                       texture=["ktx2-bc7", "dds-bc7"])
    manifest = json.loads((folder / "cumulus" / "atlas.json").read_text())
    w, h = manifest["meta"]["size"]["w"], manifest["meta"]["size"]["h"]
    maps = []
    for stem in ("sixway_positive", "sixway_negative"):
        data = (folder / "cumulus" / texture_file(stem, FORMATS[name])).read_bytes()
        level0 = data[148: 148 + w * h] if name.startswith("dds") else read_levels(data)[0]
        maps.append(decode_blocks("bc7", level0, w, h).astype(np.float64) / 255.0)
    rng = np.random.default_rng(5)
    worst, spread = 0.0, []
    with _page(folder, name) as page:
        assert page.state()["state"] == "ready", page.state()
        loaded = page.page.evaluate("() => window.cloudbake.textures")
        for view in random_directions(4, seed=11, upper=False):
            wants = []
            for _ in range(3):
                azimuth, elevation = rng.uniform(0, 360), rng.uniform(-60, 85)
                _set_sun(page, azimuth, elevation)
                want = _exposed(relight(*maps, manifest, -towards_sun(azimuth, elevation),
                                        np.asarray(COLOUR), view=view), manifest, "cumulus")
                worst = max(worst, _rms(_probe(page, 0, view), want))
                wants.append(want)
            spread.append(max(_rms(x, wants[0]) for x in wants))
        assert not page.errors, page.errors
    assert sorted(t["url"].rsplit("/", 1)[1] for t in loaded) == sorted(
        texture_file(s, FORMATS[name]) for s in ("atlas", "sixway_positive", "sixway_negative"))
    print(f"{name} six-way: worst RMS {worst:.2e} against relight() over the decoded blocks")
    assert np.median(spread) > 5 * TOL.view_rms  # the suns differ visibly
    assert worst <= TOL.view_rms


def test_a_compressed_atlas_is_blended_through_its_depth_map(tmp_path_factory, tmp_path):
    """The default bake has a depth map: the page draws the BC7 atlas through parallax, as
    reconstruct(depth=) does over the decoded blocks and depth.exr."""
    require_browser()
    folder = tiny_bake(tmp_path_factory.mktemp("depth-textures"), texture=["ktx2-bc7"])
    manifest = json.loads((folder / "cumulus" / "atlas.json").read_text())
    assert "depth" in manifest["cloudbake"]["maps"]
    depth = read_image(folder / "cumulus" / "depth.exr")
    decoded = _decoded(folder, "ktx2-bc7", tmp_path)
    directions = random_directions(4, seed=13, upper=False)
    with _page(folder, "ktx2-bc7") as page:
        assert page.state()["state"] == "ready", page.state()
        loaded = page.page.evaluate("() => window.cloudbake.textures")
        drawn = _probes(page, directions)
        assert not page.errors, page.errors
    assert [t["loader"] for t in loaded if t["url"].endswith(".ktx2")] == ["KTX2Loader"]
    worst, moved = 0.0, 0.0
    for d, image in zip(directions, drawn, strict=True):
        want = reconstruct(decoded, manifest, d, depth=depth)
        worst = max(worst, _rms(image, want))
        moved = max(moved, _rms(want, reconstruct(decoded, manifest, d)))
    assert moved > 10 * TOL.view_rms  # the depth map changes the picture
    assert worst <= TOL.view_rms
