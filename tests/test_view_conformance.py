"""The page's impostor shader equals the numpy reference runtime (`runtime.reconstruct`):
for every layout and convention we write, 20+ seeded view directions, the page's own pixels
read back as floats from a float render target (WebGL2, EXT_color_buffer_float)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cloudbake.atlas.images import read_image
from cloudbake.atlas.runtime import layout_from_manifest, reconstruct
from cloudbake.tolerances import TOL
from tests.clouds import random_directions
from tests.view_page import linear_premultiplied, page_over, require_browser, tiny_bake

# slow: headless Chromium
pytestmark = pytest.mark.slow

VIEWS = 24

CASES = {
    "hemi-octahedral-amplify": dict(layout="hemi-octahedral", convention="amplify"),
    "hemi-octahedral-godot": dict(layout="hemi-octahedral", convention="godot"),
    "octahedral": dict(layout="octahedral"),
    "latlong": dict(layout="latlong", frames=[5, 3]),
    "explicit": dict(layout="explicit", frames=None, directions=[
        [0, 1, 0], [1, 0.2, 0], [-1, 0.2, 0], [0, 0.2, 1], [0, 0.2, -1], [0.5, -0.7, 0.5]]),
    "exr-only": dict(layout="octahedral", format=["exr"]),
    "packed-premultiplied": dict(kind="field", particles=400, pack=True, alpha="premultiplied"),
}
#: Every case baked without a depth map (the plain blend), then again with one (the default):
#: the page's parallax (parallax.glsl) against reconstruct(depth=) (atlas/parallax.py).
#: And with a spread map (volumetric parallax, parallax.glsl's marchFrame) against
#: reconstruct(depth=, spread=).
PLAIN = {name: dict(case, maps=[]) for name, case in CASES.items()}
CASES = {**PLAIN, **{f"{name}-depth": dict(case, maps=["depth"]) for name, case in PLAIN.items()},
         **{f"{name}-spread": dict(case, maps=["depth", "spread"])
            for name, case in PLAIN.items()}}


def _directions(seed: int) -> np.ndarray:
    """Seeded directions over the whole sphere (hemi-octahedral clamps those below the
    horizon, as its rule says; both sides must agree there too)."""
    return random_directions(VIEWS, seed, upper=False)


def _same_blend(page_blend: dict, numpy_blend) -> None:
    """The overlay's frames and weights (blend.js) are the numpy runtime's; a frame whose
    weight is 0 may differ (on a cell's diagonal either neighbour is right)."""
    nodes, weights = numpy_blend
    assert page_blend["weights"] == pytest.approx(weights[0].tolist(), abs=TOL.float64_far)
    for got, want, w in zip(page_blend["frames"], nodes[0].tolist(), weights[0], strict=True):
        assert got == want or w < TOL.float64_far


@pytest.fixture(scope="module")
def bakes(tmp_path_factory):
    require_browser()
    root = tmp_path_factory.mktemp("conformance")
    return {name: tiny_bake(root / name, **case) for name, case in CASES.items()}


def _depth(path, manifest, kind: str = "depth"):
    """The depth atlas the page reads (depth.exr), None without --maps depth; with `kind`
    "spread", the spread atlas (spread.exr)."""
    sections = manifest["cloudbake"].get("clouds", [manifest["cloudbake"]])
    if not all(kind in s.get("maps", {}) for s in sections):
        return None
    return read_image(path.parent / f"{kind}.exr")


def _manifests(bake):
    paths = [bake / "atlas.json"] if (bake / "atlas.json").is_file() \
        else sorted(bake.glob("*/atlas.json"))
    return [(p, json.loads(p.read_text())) for p in paths]


@pytest.mark.parametrize("case", CASES)
def test_page_impostors_equal_reconstruct(bakes, case):
    bake = bakes[case]
    errors, apart = [], []
    with page_over(bake, "?still=1") as page:
        assert page.state()["state"] == "ready", page.state()
        names = page.page.evaluate("() => window.cloudbake.clouds")
        index = 0
        for path, manifest in _manifests(bake):
            images = manifest["cloudbake"]["images"]
            image_name = "atlas.png" if "atlas.png" in images else "atlas.exr"
            atlas = linear_premultiplied(path.parent / image_name, images[image_name]["alpha"])
            depth, spread = _depth(path, manifest), _depth(path, manifest, "spread")
            clouds = manifest["cloudbake"].get("clouds", [manifest["cloudbake"]])
            for section in clouds:
                name = section["cloud"]["name"]
                assert names[index] == name
                for k, d in enumerate(_directions(seed=index)):
                    got = page.page.evaluate("([i, d]) => window.cloudbake.probe(i, d)",
                                             [index, d.tolist()])
                    n = got["size"]
                    image = np.asarray(got["pixels"], dtype=np.float64).reshape(n, n, 4)
                    want = reconstruct(atlas, manifest, d, cloud=name, depth=depth,
                                       spread=spread)
                    if spread is not None:  # the march is not the fixed point it replaces
                        fixed = reconstruct(atlas, manifest, d, cloud=name, depth=depth)
                        apart.append(float(np.abs(want - fixed).max()))
                    assert want.shape == image.shape
                    _same_blend(page.page.evaluate("([i, d]) => window.cloudbake.blend(i, d)",
                                                   [index, d.tolist()]),
                                layout_from_manifest(manifest, name).blend_frames(d[None]))
                    errors.append((name, k, float(np.sqrt(np.mean((image - want) ** 2))),
                                   float(np.abs(want).max())))
                index += 1
        assert not page.errors, page.errors
    worst = max(errors, key=lambda e: e[2])
    print(f"{case}: {len(errors)} views, worst RMS {worst[2]:.2e} ({worst[0]} view {worst[1]})")
    assert len(errors) >= 20
    # the views show something (an all-empty impostor would match trivially)
    assert min(e[3] for e in errors) > 0.05
    assert worst[2] <= TOL.view_rms
    assert not apart or max(apart) > 0.05, max(apart)


def test_impostors_blend_premultiplied_over_what_is_behind(bakes):
    """ONE, ONE_MINUS_SRC_ALPHA: the result is the impostor plus (1 − its alpha) × behind."""
    bake = bakes["octahedral"]
    path, manifest = _manifests(bake)[0]
    atlas = linear_premultiplied(path.parent / "atlas.png", "straight")
    behind = np.array([0.2, 0.4, 0.7, 0.5])
    with page_over(bake, "?still=1") as page:
        for d in _directions(seed=7)[:4]:
            got = page.page.evaluate("([d, b]) => window.cloudbake.probe(0, d, b)",
                                     [d.tolist(), behind.tolist()])
            n = got["size"]
            image = np.asarray(got["pixels"], dtype=np.float64).reshape(n, n, 4)
            front = reconstruct(atlas, manifest, d)
            want = front + (1.0 - front[..., 3:4]) * behind
            assert 0.0 < front[..., 3].mean() < 1.0  # partly transparent: the blend shows
            assert np.sqrt(np.mean((image - want) ** 2)) <= TOL.view_rms
