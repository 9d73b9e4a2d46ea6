"""Each skybox face lands where the runtime spec says, not mirrored."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.fly.skybox import SkyboxDrawer
from cloudbake.fly.view import FlyView
from cloudbake.sky import FACES

#: The spec's words ("Skybox"), written out independently of sky.FACE_AXES:
#: face → (the axis looked along, image-up, image-right).
SPEC = {
    "nz": ((0, 0, -1), (0, 1, 0), (1, 0, 0)),
    "px": ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    "pz": ((0, 0, 1), (0, 1, 0), (-1, 0, 0)),
    "nx": ((-1, 0, 0), (0, 1, 0), (0, 0, -1)),
    "py": ((0, 1, 0), (0, 0, 1), (1, 0, 0)),
    "ny": ((0, -1, 0), (0, 0, -1), (1, 0, 0)),
}
SIZE = 32


@pytest.mark.parametrize("face", FACES)
def test_face_lands_unmirrored(ctx, float_target, face):
    faces = {f: np.zeros((16, 16, 3), np.float32) for f in FACES}
    faces[face][:8, 8:] = 1.0  # a white top-right quadrant on the face under test only
    forward, up, right = (np.array(v, float) for v in SPEC[face])
    view = FlyView(np.zeros(3), forward, up, 90.0, SIZE, SIZE, 0.1, 10.0)
    assert np.allclose(view.basis()[0], right)  # the camera's image-right is the spec's
    sky = SkyboxDrawer(ctx, faces)
    target = float_target(SIZE)
    try:
        sky.draw(target.fbo, view)
    finally:
        sky.release()
    image = target.read()[..., 0]
    h = SIZE // 2
    quadrants = [image[:h, :h].mean(), image[:h, h:].mean(), image[h:, :h].mean(),
                 image[h:, h:].mean()]
    assert quadrants[1] > 0.95 and max(quadrants[0], quadrants[2], quadrants[3]) < 0.05
