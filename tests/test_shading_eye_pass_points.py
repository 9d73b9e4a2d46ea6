"""The eye pass's point sprites: every texel inside a disk is drawn, the kernel is the float64
oracle's far from the framebuffer's origin too, and a sprite over GL's point-size limit falls
back to quads with the same image."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.gl.context import release_framebuffer
from cloudbake.reference.eye_pass import eye_pass_oracle
from cloudbake.scene import Cloud, default_sun
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL
from cloudbake.views.camera import Camera, frame_up


def _frame(ctx, eye: EyePass, size: int, origin: tuple[int, int], direction, up) -> np.ndarray:
    """Render into a size² viewport at `origin` of a larger framebuffer; that viewport, float64."""
    width, height = origin[0] + size, origin[1] + size
    texture = ctx.texture((width, height), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[texture])
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 0.0)
    try:
        eye.render(fbo, (*origin, size, size), direction, up)
        data = fbo.read(viewport=(*origin, size, size), components=4, dtype="f4")
    finally:
        release_framebuffer(ctx, fbo, texture)
    return np.frombuffer(data, "f4").reshape(size, size, 4).astype(np.float64)


def _random_cloud(seed: int, n: int = 40) -> tuple[Cloud, np.ndarray]:
    rng = np.random.default_rng(seed)
    cloud = Cloud.from_arrays("t", rng.uniform(-1, 1, (n, 3)), rng.uniform(0.05, 0.4, n))
    return cloud, rng.uniform(0.0, 1.0, (1, n, 3))


@pytest.mark.parametrize(("size", "origin"), [
    (64, (0, 0)),
    pytest.param(256, (3840, 3832), marks=pytest.mark.slow),  # heavy: a 4096² float target
    (240, (1000, 2000))])
def test_sprites_match_the_reference_anywhere_in_the_atlas(ctx, size, origin):
    sun = default_sun()
    for seed in range(3):
        cloud, lit = _random_cloud(seed)
        direction = np.random.default_rng(seed + 10).normal(size=3)
        direction /= np.linalg.norm(direction)
        up = frame_up(direction)
        eye = EyePass(ctx, cloud, [sun], lit, ModelParams())
        try:
            image = _frame(ctx, eye, size, origin, direction, up)
            camera = Camera.fitted(direction, up, np.zeros(3), eye.radius)
            assert eye._frame_draw(camera, (*origin, size, size))[0] == "points"
        finally:
            eye.release()
        reference = eye_pass_oracle(cloud, lit, ModelParams(), direction, up, size, lights=[sun])
        np.testing.assert_allclose(image, reference, rtol=TOL.eye_pass_rtol, atol=TOL.eye_pass_atol)


def test_every_texel_inside_a_disk_is_drawn(ctx):
    """The sprite square must hold each disk whole, sub-pixel snapping included."""
    size, rng = 128, np.random.default_rng(7)
    missed = inside_total = 0
    for _ in range(10):
        n = 200
        positions = np.concatenate([rng.uniform(-0.9, 0.9, (n, 2)), np.zeros((n, 1))], axis=1)
        positions[:2] = [[-1.0, -1.0, 0.0], [1.0, 1.0, 0.0]]  # fix the bounding sphere
        radii = rng.uniform(0.005, 0.08, n)
        radii[:2] = 0.001
        cloud = Cloud.from_arrays("t", positions, radii)
        centre, radius = cloud.bounding_sphere()
        eye = EyePass(ctx, cloud, [], np.zeros((0, n, 3)), ModelParams())
        try:
            alpha = _frame(ctx, eye, size, (0, 0), np.array([0.0, 0.0, 1.0]),
                           np.array([0.0, 1.0, 0.0]))[..., 3]
        finally:
            eye.release()
        axis = (np.arange(size) + 0.5) / size * 2.0 * radius - radius
        x, y = np.meshgrid(axis + centre[0], axis + centre[1])
        inside = np.zeros((size, size), dtype=bool)
        for (px, py, _), r in zip(positions, radii, strict=True):
            inside |= np.hypot(x - px, y - py) < 0.999 * r  # beyond, float32 rounds s(f) to 0
        missed += int(np.sum(inside & (alpha == 0.0)))
        inside_total += int(inside.sum())
    assert inside_total > 10_000
    assert missed == 0


def test_sprites_over_the_point_size_limit_fall_back_to_quads(ctx):
    cloud, lit = _random_cloud(4)
    sun, direction = default_sun(), np.array([0.0, 0.0, 1.0])
    up = frame_up(direction)
    images = {}
    for limit in (None, 1.0):
        eye = EyePass(ctx, cloud, [sun], lit, ModelParams())
        if limit is not None:
            eye._max_point_px = limit  # as a GL whose largest point is 1 px would say
        try:
            images[limit] = _frame(ctx, eye, 64, (0, 0), direction, up)
            camera = Camera.fitted(direction, up, np.zeros(3), eye.radius)
            kind = eye._frame_draw(camera, (0, 0, 64, 64))[0]
        finally:
            eye.release()
        assert kind == ("points" if limit is None else "quads")
    np.testing.assert_allclose(images[1.0], images[None], rtol=TOL.eye_pass_rtol,
                               atol=TOL.eye_pass_atol)
    assert np.any(images[1.0] != 0.0)
