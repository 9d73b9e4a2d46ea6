"""Where methods fail (spec/quality.md, "the stability suite"): what must hold in each case."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.views.camera import frame_up

SUN = Light("sun", "", np.array([0.0, -1.0, 0.0]), np.ones(3))


def blob(n: int, seed: int = 0, offset=(0.0, 0.0, 0.0), radius: float = 0.15) -> Cloud:
    rng = np.random.default_rng(seed)
    return Cloud.from_arrays("blob", rng.normal(size=(n, 3)) * 0.5 + offset, radius)


def render(ctx, cloud: Cloud, params: ModelParams, direction, size: int = 64) -> np.ndarray:
    shaded = shade(ctx, cloud, [SUN], params)
    texture = ctx.texture((size, size), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[texture])
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 0.0)
    eye = EyePass(ctx, cloud, [SUN], shaded.lit, params)
    d = np.asarray(direction, dtype=np.float64)
    d /= np.linalg.norm(d)
    eye.render(fbo, (0, 0, size, size), d, frame_up(d))
    image = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32)
    eye.release()
    from cloudbake.gl.context import release_framebuffer

    release_framebuffer(ctx, fbo, texture)
    return image.reshape(size, size, 4), shaded


@pytest.mark.parametrize("g", [0.3, 0.6, 0.9, -0.5])
def test_forward_peaked_phase_stays_bounded(ctx, g):
    """A forward factor p(0)·scatter > 1 would make the light pass grow without bound."""
    params = ModelParams(phase="henyey-greenstein", g=g)
    image, shaded = render(ctx, blob(800), params, [0.3, -0.9, 0.2])
    assert np.isfinite(image).all() and np.isfinite(shaded.lit).all()
    assert shaded.transmittance.max() <= 1.0 + 1e-6  # I never exceeds the unshadowed I0 = 1
    assert 0.0 <= image[..., 3].min() and image[..., 3].max() <= 1.0 + 1e-6


@pytest.mark.parametrize("direction", [[0, 1, 0], [0, -1, 0], [0, -1, 1e-7], [1, 0, 0]])
def test_view_along_the_light_or_the_up_axis(ctx, direction):
    image, _ = render(ctx, blob(300), ModelParams(), direction)
    assert np.isfinite(image).all()
    assert image[..., 3].max() > 0.1  # the cloud is in the frame


def test_far_from_the_origin_bakes_as_at_the_origin(ctx):
    near, _ = render(ctx, blob(400), ModelParams(), [0.2, 0.5, 1.0])
    far, _ = render(ctx, blob(400, offset=(1e5, 1e5, -1e5)), ModelParams(), [0.2, 0.5, 1.0])
    assert np.abs(near - far).max() < 1e-3


def test_single_particle_and_coincident_particles(ctx):
    one, _ = render(ctx, Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], 1.0), ModelParams(),
                    [0, 0, 1])
    assert abs(one[..., 3].max() - 0.4) < 0.01  # v0 at the centre
    stack = Cloud.from_arrays("stack", np.zeros((50, 3)), 1.0)
    image, shaded = render(ctx, stack, ModelParams(), [0, 0, 1])
    assert np.isfinite(image).all() and image[..., 3].max() <= 1.0 + 1e-6
    assert np.all(np.diff(np.sort(shaded.transmittance[0])) >= -1e-9)


@pytest.mark.parametrize("radius", [1e-4, 50.0])
def test_particles_far_smaller_or_larger_than_a_texel(ctx, radius):
    rng = np.random.default_rng(1)
    cloud = Cloud.from_arrays("odd", rng.normal(size=(200, 3)), radius)
    image, shaded = render(ctx, cloud, ModelParams(), [0.3, 0.4, 0.8])
    assert np.isfinite(image).all() and np.isfinite(shaded.transmittance).all()
    assert 0.0 <= shaded.transmittance.min() and shaded.transmittance.max() <= 1.0 + 1e-6
