"""fly/quads.py: the capture frustum's quad worked out by hand, and the one quad drawer's
pixels against the premultiplied blend done in numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.fly.quads import (
    QuadDrawer,
    capture_basis,
    fitted_fov_deg,
    quad_corners,
    square_corners,
)
from cloudbake.gl.target import FloatTarget
from cloudbake.tolerances import TOL

SIZE = 16


def test_the_fitted_frustum_is_the_cone_tangent_to_the_sphere():
    # At d = 2R the tangent from the eye makes sin θ = R/d = 1/2: θ = 30°, 60° in all.
    assert fitted_fov_deg(200.0, 100.0) == pytest.approx(60.0, abs=TOL.float64)
    assert fitted_fov_deg(50.0, 100.0) == pytest.approx(180.0, abs=TOL.float64)  # inside


def test_the_quad_spans_the_capture_frustum_at_the_centre():
    eye, centre, radius = np.array([0.0, 0.0, 300.0]), np.array([10.0, 20.0, 0.0]), 100.0
    basis = capture_basis(eye, centre, np.array([0.0, 1.0, 0.0]))
    distance = float(np.linalg.norm(centre - eye))
    corners = quad_corners(centre, basis, distance, radius)
    half_angle = math.radians(fitted_fov_deg(distance, radius) / 2)
    for edge_middle in ((corners[0] + corners[1]) / 2, (corners[1] + corners[3]) / 2):
        # Seen from the eye, each edge's middle lies on the frustum's side.
        to_middle, to_centre = edge_middle - eye, centre - eye
        cos = to_middle @ to_centre / (np.linalg.norm(to_middle) * np.linalg.norm(to_centre))
        assert math.acos(cos) == pytest.approx(half_angle, abs=TOL.float64_far)
    assert np.allclose(corners.mean(axis=0), centre, atol=TOL.float64_far)
    assert np.allclose((corners - centre) @ basis[2], 0.0, atol=TOL.float64_far)  # one plane


def test_square_corners_run_in_triangle_strip_order():
    basis = np.eye(3)
    corners = square_corners(np.array([1.0, 2.0, 3.0]), basis, 0.5)
    assert corners.tolist() == [[0.5, 1.5, 3.0], [1.5, 1.5, 3.0], [0.5, 2.5, 3.0],
                                [1.5, 2.5, 3.0]]


def _texture(ctx, pixels: np.ndarray, *, top_row_first: bool = False):
    """A float texture of `pixels` (given top row first): GL's row 0 is their bottom row, as
    the pool's textures hold a capture, or with `top_row_first` their top row, as fly's atlas
    textures hold the image (t = 0 is the atlas's top row)."""
    rows = pixels if top_row_first else pixels[::-1]
    texture = ctx.texture((pixels.shape[1], pixels.shape[0]), 4,
                          np.ascontiguousarray(rows).astype("f4").tobytes(), dtype="f4")
    texture.filter = ctx.NEAREST, ctx.NEAREST
    return texture


def _premultiplied(rng, shape) -> np.ndarray:
    alpha = rng.uniform(0.0, 1.0, (*shape, 1))
    return np.concatenate([rng.uniform(0.0, 1.0, (*shape, 3)) * alpha, alpha], axis=-1)


def test_a_screen_quad_blends_its_texture_over_the_frame(ctx):
    rng = np.random.default_rng(4)
    image, under = _premultiplied(rng, (SIZE, SIZE)), (0.1, 0.2, 0.3, 0.5)
    texture, drawer = _texture(ctx, image), QuadDrawer(ctx)
    target = FloatTarget(ctx, SIZE)
    try:
        target.clear(under)
        drawer.draw_screen(target.fbo, [texture])
        got = target.read()
    finally:
        for thing in (texture, drawer, target):
            thing.release()
    # ONE, ONE_MINUS_SRC_ALPHA: src + (1 − a_src)·dst, pixel for texel (one to one).
    expected = image + (1.0 - image[..., 3:4]) * np.array(under)
    assert np.allclose(got, expected, atol=TOL.float32)


def test_a_quad_covers_the_pixels_its_corners_project_to(ctx):
    colour = np.array([0.2, 0.4, 0.1, 0.5])
    texture, drawer = _texture(ctx, np.tile(colour, (2, 2, 1))), QuadDrawer(ctx)
    target = FloatTarget(ctx, SIZE)
    # An eye-relative quad and a projection that sends x, y to clip x/4, y/4 (z to 0).
    corners = square_corners(np.array([0.5, -1.0, -3.0]), np.eye(3), 1.5)
    projection = np.diag([0.25, 0.25, 0.0, 1.0])
    try:
        target.clear()
        drawer.draw(target.fbo, [texture], corners, projection)
        got = target.read()
    finally:
        for thing in (texture, drawer, target):
            thing.release()
    # Clip x in [-1/4, 1/2], y in [-5/8, 1/8]: pixel centres (i + 0.5)/8 − 1 inside that.
    centres = (np.arange(SIZE) + 0.5) / (SIZE / 2) - 1.0
    inside_x = (centres > -0.25) & (centres < 0.5)
    inside_y = (centres[::-1] > -0.625) & (centres[::-1] < 0.125)  # rows run top first
    covered = inside_y[:, None] & inside_x[None, :]
    assert covered.sum() == 6 * 6
    assert np.allclose(got[covered], colour, atol=TOL.float32)
    assert np.all(got[~covered] == 0.0)


def test_each_sampler_reads_its_own_unit(ctx):
    """The atlas shader through the same drawer: weights pick the frame rects' texels."""
    rng = np.random.default_rng(9)
    atlas = _premultiplied(rng, (SIZE, 2 * SIZE))  # two frames side by side
    texture = _texture(ctx, atlas, top_row_first=True)
    from cloudbake.fly.atlas import fragment_shader

    drawer = QuadDrawer(ctx, samplers=("atlas", "depth_map"), fragment_source=fragment_shader())
    target = FloatTarget(ctx, SIZE)
    program = drawer.program
    program["rects"].write(np.array([[SIZE, 0, SIZE, SIZE], [0, 0, SIZE, SIZE],
                                     [0, 0, SIZE, SIZE]], dtype="f4").tobytes())
    program["weights"].write(np.array([0.25, 0.75, 0.0], dtype="f4").tobytes())
    program["atlas_size"].value = (2.0 * SIZE, float(SIZE))
    try:
        target.clear()
        drawer.draw_screen(target.fbo, [texture, texture])  # no parallax: depth unread
        got = target.read()
    finally:
        for thing in (texture, drawer, target):
            thing.release()
    expected = 0.25 * atlas[:, SIZE:] + 0.75 * atlas[:, :SIZE]
    assert np.allclose(got, expected, atol=TOL.float32)
