"""The page relights six-way bakes (README, "Looking at a bake"): its impostor under a sun,
read back as floats from a float render target, equals the reference runtime `relight()` over
seeded views and seeded suns; a sun along one of a frame's axes shows that axis' map channel;
the sun control (panel, keys, --sun) drives it, and a bake without maps has none.
The oracle's sun direction comes from the documented compass (view_page.towards_sun), written
again there, not taken from the page."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from cloudbake.atlas.images import read_image
from cloudbake.atlas.relight import relight
from cloudbake.atlas.runtime import cloud_section, frame_image, frame_rects
from cloudbake.tolerances import TOL
from tests.clouds import random_directions
from tests.view_page import page_over, require_browser, tiny_bake, towards_sun

# slow: headless Chromium
pytestmark = pytest.mark.slow

SIXWAY = {"maps": ["six-way"]}
CASES = {
    "single-exr": dict(**SIXWAY),
    # a packed atlas of several clouds, at an exposure the relit view must apply as well
    "packed": dict(kind="field", particles=400, pack=True, exposure=1.5, **SIXWAY),
    # maps the browser decodes from 16-bit PNG to 8 bits (straight alpha)
    "png-only": dict(layout="octahedral", format=["png"], **SIXWAY),
    # the particle-system sprite: one frame, explicit (examples/sixway_sprite.toml)
    "sprite": dict(layout="explicit", frames=None, directions=[[0, 0.2, 1]],
                   maps_method="exact", **SIXWAY),
    # relit through the depth map (parallax.glsl, relight(depth=))
    "depth": dict(maps=["six-way", "depth"]),
    "packed-depth": dict(kind="field", particles=400, pack=True, maps=["six-way", "depth"]),
    # relit step by step through volumetric parallax (marchFrame, relight(depth=, spread=))
    "spread": dict(maps=["six-way", "depth", "spread"]),
}
VIEWS, SUNS = 6, 4
COLOUR = [1.3, 0.9, 0.6]


def sun_angles(towards: np.ndarray) -> tuple[float, float]:
    x, y, z = np.asarray(towards, dtype=np.float64) / np.linalg.norm(towards)
    return math.degrees(math.atan2(x, -z)), math.degrees(math.asin(np.clip(y, -1.0, 1.0)))


def _maps(folder: Path, manifest: dict) -> tuple[np.ndarray, np.ndarray]:
    """Both maps as relight() takes them (linear, premultiplied by positive's alpha), from the
    file the page reads (EXR where there is one)."""
    images = manifest["cloudbake"].get("maps") or manifest["cloudbake"]["clouds"][0]["maps"]
    images = images["six-way"]["images"]
    suffix = "exr" if "sixway_positive.exr" in images else "png"
    positive = read_image(folder / f"sixway_positive.{suffix}").astype(np.float64)
    negative = read_image(folder / f"sixway_negative.{suffix}").astype(np.float64)
    if images[f"sixway_positive.{suffix}"]["alpha"] == "straight":
        alpha = positive[..., 3:4]
        positive[..., :3] *= alpha
        negative[..., :3] *= alpha
    return positive, negative


def _manifests(bake: Path) -> list[tuple[Path, dict]]:
    paths = [bake / "atlas.json"] if (bake / "atlas.json").is_file() \
        else sorted(bake.glob("*/atlas.json"))
    return [(p, json.loads(p.read_text())) for p in paths]


def _clouds(bake: Path):
    """(index on the page, name, manifest, positive, negative, depth, spread) of every
    cloud (depth and spread: None where the bake has none)."""
    index = 0
    for path, manifest in _manifests(bake):
        positive, negative = _maps(path.parent, manifest)
        depth, spread = (read_image(path.parent / f"{m}.exr")
                         if (path.parent / f"{m}.exr").is_file() else None
                         for m in ("depth", "spread"))
        for section in manifest["cloudbake"].get("clouds", [manifest["cloudbake"]]):
            yield index, section["cloud"]["name"], manifest, positive, negative, depth, spread
            index += 1


def _exposed(image: np.ndarray, manifest: dict, name: str) -> np.ndarray:
    """The cloud's exposure on the relit colour, as its 8-bit outputs (and preview.png)."""
    factor = cloud_section(manifest, name)["exposure"]["factor"]
    return np.concatenate([image[..., :3] * factor, image[..., 3:]], axis=-1)


def _probe(page, index: int, direction) -> np.ndarray:
    got = page.page.evaluate("([i, d]) => window.cloudbake.probe(i, d)",
                             [index, list(map(float, direction))])
    n = got["size"]
    return np.asarray(got["pixels"], dtype=np.float64).reshape(n, n, 4)


def _set_sun(page, azimuth, elevation, colour=COLOUR, intensity=1.0) -> dict:
    return page.page.evaluate("(s) => window.cloudbake.setSun(s)", {
        "azimuth": float(azimuth), "elevation": float(elevation),
        "colour": list(colour), "intensity": float(intensity)})


def _rms(a, b) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


@pytest.fixture(scope="module")
def bakes(tmp_path_factory):
    require_browser()
    root = tmp_path_factory.mktemp("sixway-view")
    return {name: tiny_bake(root / name, **case) for name, case in CASES.items()}


@pytest.mark.parametrize("case", CASES)
def test_page_relights_as_relight(bakes, case):
    bake = bakes[case]
    bound = TOL.view_rms if case != "png-only" else TOL.view_png16_rms
    rng = np.random.default_rng(len(case))
    errors, spread = [], []
    with page_over(bake, "?still=1") as page:
        assert page.page.evaluate("() => window.cloudbake.relightable")
        for index, name, manifest, positive, negative, depth, volume in _clouds(bake):
            for k, view in enumerate(random_directions(VIEWS, seed=index, upper=False)):
                wants = []
                for _ in range(SUNS):
                    azimuth, elevation = rng.uniform(0, 360), rng.uniform(-60, 85)
                    intensity = rng.uniform(0.5, 2.0)
                    _set_sun(page, azimuth, elevation, intensity=intensity)
                    want = relight(positive, negative, manifest,
                                   -towards_sun(azimuth, elevation),
                                   np.multiply(COLOUR, intensity), view=view, cloud=name,
                                   depth=depth, spread=volume)
                    want = _exposed(want, manifest, name)
                    errors.append((name, k, _rms(_probe(page, index, view), want)))
                    wants.append(want)
                spread.append(max(_rms(w, wants[0]) for w in wants))
        assert not page.errors, page.errors
    worst = max(errors, key=lambda e: e[2])
    print(f"{case}: {len(errors)} relit views, worst RMS {worst[2]:.2e} ({worst[0]} view "
          f"{worst[1]}); suns change a view by up to {max(spread):.3f} RMS")
    assert np.median(spread) > 5 * bound  # the suns differ visibly: a sun ignored would fail
    assert worst[2] <= bound


@pytest.mark.parametrize("case", ["single-exr", "packed"])
def test_a_sun_along_a_frame_axis_shows_that_axis_map(bakes, case):
    """Seen along a frame's own direction, with the sun exactly on one of that frame's six
    axes, the page shows the map channel of that axis × light colour + ambient × opacity."""
    index, name, manifest, positive, negative, _, _ = next(_clouds(bakes[case]))
    section = cloud_section(manifest, name)
    frame = section["frames"][len(section["frames"]) // 2 + 1]
    d = np.array(frame["direction"], dtype=np.float64)
    d /= np.linalg.norm(d)
    right = np.cross(frame["up"], d)
    right /= np.linalg.norm(right)
    axes = [right, np.cross(d, right), -d]  # x right, y up, z back (the spec's basis)
    rect = frame_rects(manifest, name)[(frame["row"], frame["col"])]
    pos, neg = frame_image(positive, rect), frame_image(negative, rect)
    ambient = manifest["cloudbake"]["model"]["ambient"]
    with page_over(bakes[case], "?still=1") as page:
        for i in range(6):
            sign, maps = (1.0, pos) if i < 3 else (-1.0, neg)
            state = _set_sun(page, *sun_angles(sign * axes[i % 3]), colour=COLOUR)
            assert np.allclose(state["towards"], sign * axes[i % 3], atol=TOL.float64_far)
            want = maps[..., i % 3, None] * COLOUR + ambient * pos[..., 3:4]
            want = _exposed(np.concatenate([want, pos[..., 3:4]], axis=-1), manifest, name)
            got = _probe(page, index, d)
            assert _rms(got, want) <= TOL.view_rms, (i, _rms(got, want))
            assert want[..., :3].max() > 0.05  # the channel holds light
