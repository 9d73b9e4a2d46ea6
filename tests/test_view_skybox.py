"""The page shows each skybox face where README "Skybox faces" puts it, not mirrored: a 90° view
along each axis is that face's picture (one page, as `cloudbake view --screenshot` takes it)."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake import sky
from cloudbake.atlas.images import read_image
from cloudbake.view.app import view_query
from tests.view_page import page_over, require_browser, tiny_bake

# slow: headless Chromium
pytestmark = pytest.mark.slow

SIZE = 48
#: Looking along each axis; up and down tip the head from facing −Z (pitch stops at 89.9°).
TARGETS = {"px": (1, 0, 0), "nx": (-1, 0, 0), "pz": (0, 0, 1), "nz": (0, 0, -1),
           "py": (0, 1, -1e-9), "ny": (0, -1, -1e-9)}
#: Far from the cloud, so it covers no pixel; the sky is at infinity.
EYE = np.array([3.0e6, 3.0e6, 3.0e6])


def _faces() -> dict[str, np.ndarray]:
    """Faces whose texels show their own direction, (d + 1)/2: every mirror or swap shows."""
    return {f: ((sky.face_directions(f, SIZE) + 1) / 2).astype(np.float32) for f in sky.FACES}


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    require_browser()
    root = tmp_path_factory.mktemp("skybox")
    sky.write_faces(root / "sky", _faces())
    with page_over(tiny_bake(root), size=(SIZE, SIZE), skybox=root / "sky", wait=False) as page:
        page.sky = root / "sky"
        yield page


@pytest.mark.parametrize("face", sky.FACES)
def test_view_along_an_axis_is_its_face(page, tmp_path, face):
    address = page.page.url.split("?")[0]
    page.page.goto(address + view_query(EYE, EYE + np.array(TARGETS[face]), 90.0, still=1))
    page.page.wait_for_function("() => window.cloudbake && window.cloudbake.state === 'ready'")
    shot = tmp_path / f"{face}.png"
    shot.write_bytes(page.page.locator("#view").screenshot())
    seen = read_image(shot)[..., :3]
    stored = read_image(page.sky / f"{face}.tga")[..., :3]
    error = np.abs(seen - stored).mean()
    mirrored = np.abs(seen - stored[:, ::-1]).mean()
    assert error < 0.01, (face, error)
    assert mirrored > 10 * error
    assert not page.errors
