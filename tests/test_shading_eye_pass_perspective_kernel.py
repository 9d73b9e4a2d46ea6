"""A billboard at an angle to a perspective camera's image plane (fly's direct drawing: each
cloud's particles face the eye → centre axis, seen through the view's camera) carries the
splat kernel over its own plane: every pixel against the kernel where the pixel's ray meets
the billboard (float64 ray casting here, not the shader's interpolation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.scene import Cloud
from cloudbake.shading.colors import display_opacity
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL
from cloudbake.views.camera import Camera, perspective_view_projection, view_basis

SIZE, FOV = 64, 70.0
EYE = np.array([0.0, 0.0, 9.0])
UP = np.array([0.0, 1.0, 0.0])


def _kernel_seen(tilt_deg: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """(rendered alpha, expected alpha), rows bottom-up, of one particle at the origin whose
    billboard faces `tilt_deg` away from the view axis (about +Y)."""
    t = math.radians(tilt_deg)
    basis = view_basis(np.array([math.sin(t), 0.0, math.cos(t)]), UP)  # right, up, back
    matrix = perspective_view_projection(EYE, np.zeros(3), UP, FOV, 1.0, 0.5, 50.0)
    camera = Camera(matrix, basis, EYE)
    cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], [radius])
    return _render(cloud, camera), _cast(cloud, basis, radius)


def _render(cloud: Cloud, camera: Camera) -> np.ndarray:
    from cloudbake.gl.context import shared_context
    from cloudbake.gl.target import FloatTarget

    ctx = shared_context()
    eye_pass = EyePass(ctx, cloud, [], np.zeros((0, 1, 3)), ModelParams())
    try:
        with FloatTarget(ctx, SIZE) as target:
            target.clear()
            eye_pass.draw(camera, [(target, (0, 0, SIZE, SIZE))])
            return target.read(bottom_up=True)[..., 3].astype(np.float64)
    finally:
        eye_pass.release()


def _cast(cloud: Cloud, basis: np.ndarray, radius: float) -> np.ndarray:
    """Each pixel centre's ray from the eye, met with the billboard's plane: the kernel
    2f³ − 3f² + 1 at f = distance from the centre / R, times the particle's opacity."""
    right, up, back = view_basis(EYE, UP)  # the camera looks from EYE at the origin
    tan = math.tan(math.radians(FOV) / 2.0)
    s = ((np.arange(SIZE) + 0.5) / SIZE * 2.0 - 1.0) * tan
    rays = (-back + s[None, :, None] * right + s[:, None, None] * up)  # row 0 at the bottom
    normal = basis[2]
    depth = -(EYE @ normal) / (rays @ normal)  # plane through the origin
    hit = EYE + depth[..., None] * rays
    f = np.minimum(np.hypot(hit @ basis[0], hit @ basis[1]) / radius, 1.0)
    opacity = float(display_opacity(cloud, ModelParams())[0])
    return opacity * ((2.0 * f - 3.0) * f * f + 1.0)


@pytest.mark.parametrize("tilt_deg", [0.0, 55.0])
def test_the_kernel_lies_on_the_billboard_plane(tilt_deg):
    rendered, expected = _kernel_seen(tilt_deg, 4.0)
    assert expected.max() > 0.3 and (expected > 0).mean() > 0.2  # a large splat on screen
    assert np.abs(rendered - expected).max() <= TOL.eye_pass_perspective_kernel
