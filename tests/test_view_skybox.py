"""The page shows each skybox face where spec/runtime.md puts it, not mirrored: a 90° view
along each axis (through `cloudbake view --screenshot`) is that face's picture."""

from __future__ import annotations

import numpy as np
import pytest
from view_page import require_browser, tiny_bake

from cloudbake import sky
from cloudbake.atlas.images import read_image
from cloudbake.view.app import screenshot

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
def bake(tmp_path_factory):
    require_browser()
    return tiny_bake(tmp_path_factory.mktemp("skybox"))


@pytest.mark.parametrize("face", sky.FACES)
def test_view_along_an_axis_is_its_face(bake, tmp_path, face):
    faces = _faces()
    sky.write_faces(tmp_path / "sky", faces)
    shot = tmp_path / f"{face}.png"
    screenshot(bake, shot, eye=EYE, target=EYE + np.array(TARGETS[face]), size=(SIZE, SIZE),
               fov=90.0, skybox=tmp_path / "sky")
    seen = read_image(shot)[..., :3]
    stored = read_image(tmp_path / "sky" / f"{face}.tga")[..., :3]
    error = np.abs(seen - stored).mean()
    mirrored = np.abs(seen - stored[:, ::-1]).mean()
    assert error < 0.01, (face, error)
    assert mirrored > 10 * error
