"""Tiny bakes and a headless page over them, for the tests of `cloudbake view`.

Where Chromium, Playwright or the pinned three.js is missing, `require_browser` skips the test
with the reason (tools/setup.sh --test installs all three).
"""

from __future__ import annotations

import atexit
import json
import math
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from cloudbake import api
from cloudbake.atlas.images import read_image, srgb_decode


def require_three() -> None:
    from cloudbake.errors import CloudbakeError
    from cloudbake.view.server import three_build

    try:
        three_build()
    except CloudbakeError as exc:
        pytest.skip(str(exc))


def require_browser() -> None:
    from cloudbake.errors import CloudbakeError
    from cloudbake.view.browser import chromium_path
    from cloudbake.view.server import three_build

    try:
        import playwright  # noqa: F401
    except ImportError:
        pytest.skip("playwright is not installed (the test extra); run tools/setup.sh --test")
    try:
        chromium_path()
        three_build()
    except CloudbakeError as exc:
        pytest.skip(str(exc))


#: One private bake per set of tiny_bake arguments in this test process.
_BAKED: dict[str, Path] = {}


def tiny_bake(folder: Path, kind: str = "cumulus", particles: int = 300, **bake) -> Path:
    """A bake of a generated cloud (or field), a few frames of small tiles: seconds.

    `folder` gets the stage and its bake as `bake/`. The same arguments are baked once per test
    process and copied after that (a bake is byte-identical for the same input and options,
    tests/test_golden.py), so a test may change its copy freely.
    """
    key = json.dumps([kind, particles, bake], sort_keys=True)
    if key not in _BAKED:
        _BAKED[key] = _bake_once(kind, particles, bake)
    shutil.copytree(_BAKED[key], folder, dirs_exist_ok=True)
    return folder / "bake"


def _bake_once(kind: str, particles: int, bake: dict) -> Path:
    folder = Path(tempfile.mkdtemp(prefix="cloudbake-tiny-bake-"))
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    stage = folder / f"{kind}.usda"
    api.generate(kind, str(stage), particles=particles, overwrite=True)
    settings = {k: v for k, v in {"frames": 4, "tile": 32, **bake}.items() if v is not None}
    api.bake(str(stage), str(folder / "bake"), api.options_from(None, {"bake": settings}))
    return folder


def towards_sun(azimuth: float, elevation: float) -> np.ndarray:
    """The unit direction towards the page's sun at (azimuth°, elevation°), as README "Looking
    at a bake" defines them: compass azimuth (0 = north = −Z, 90 = east = +X), elevation above
    the horizon."""
    a, e = math.radians(azimuth), math.radians(elevation)
    return np.array([math.cos(e) * math.sin(a), math.sin(e), -math.cos(e) * math.cos(a)])


def linear_premultiplied(image: Path, alpha: str) -> np.ndarray:
    """An atlas as an engine blends it (float64): atlas.png sRGB decoded, alpha premultiplied;
    atlas.exr as stored (linear, premultiplied)."""
    stored = read_image(image).astype(np.float64)
    if image.suffix == ".exr":
        return stored
    colour = srgb_decode(stored[..., :3])
    if alpha == "straight":
        colour = colour * stored[..., 3:4]
    return np.concatenate([colour, stored[..., 3:4]], axis=-1)


@contextmanager
def page_over(folder: Path, query: str = "", size=(320, 240), skybox=None, wait=True):
    """A served bake and headless Chromium on it (cloudbake.view.browser.Page)."""
    from cloudbake.view.app import prepare, served_page

    with served_page(prepare(folder, skybox), query, size, wait=wait) as page:
        yield page
