"""Where methods fail (degenerate inputs): what must hold in each case."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up
from tests.convergence import ConvergenceCheck

SUN = Light("sun", "", np.array([0.0, -1.0, 0.0]), np.ones(3))


def blob(n: int, seed: int = 0, offset=(0.0, 0.0, 0.0), radius: float = 0.15) -> Cloud:
    rng = np.random.default_rng(seed)
    return Cloud.from_arrays("blob", rng.normal(size=(n, 3)) * 0.5 + offset, radius)


def render(ctx, cloud: Cloud, params: ModelParams, direction, size: int = 64) -> np.ndarray:
    shaded = shade(ctx, cloud, [SUN], params)
    d = np.asarray(direction, dtype=np.float64)
    d /= np.linalg.norm(d)
    with FloatTarget(ctx, size) as target:
        target.clear()
        eye = EyePass(ctx, cloud, [SUN], shaded.lit, params)
        eye.render(target, (0, 0, size, size), d, frame_up(d))
        image = target.read(bottom_up=True).copy()
        eye.release()
    return image, shaded


@pytest.mark.parametrize("g", [0.3, 0.6, 0.9, -0.5])
def test_forward_peaked_phase_stays_bounded(ctx, g):
    """A forward factor p(0)·scatter > 1 would make the light pass grow without bound."""
    params = ModelParams(phase="henyey-greenstein", g=g)
    image, shaded = render(ctx, blob(800), params, [0.3, -0.9, 0.2])
    assert np.isfinite(image).all() and np.isfinite(shaded.lit).all()
    assert shaded.transmittance.max() <= 1.0 + TOL.float32  # I never exceeds the unshadowed I0 = 1
    assert 0.0 <= image[..., 3].min() and image[..., 3].max() <= 1.0 + TOL.float32


@pytest.mark.parametrize("direction", [[0, 1, 0], [0, -1, 0], [0, -1, 1e-7], [1, 0, 0]])
def test_view_along_the_light_or_the_up_axis(ctx, direction):
    image, _ = render(ctx, blob(300), ModelParams(), direction)
    assert np.isfinite(image).all()
    assert image[..., 3].max() > 0.1  # the cloud is in the frame


def test_single_particle_and_coincident_particles(ctx):
    one, _ = render(ctx, Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], 1.0), ModelParams(),
                    [0, 0, 1])
    assert abs(one[..., 3].max() - 0.4) < 0.01  # v0 at the centre
    stack = Cloud.from_arrays("stack", np.zeros((50, 3)), 1.0)
    image, shaded = render(ctx, stack, ModelParams(), [0, 0, 1])
    assert np.isfinite(image).all() and image[..., 3].max() <= 1.0 + TOL.float32
    assert np.all(np.diff(np.sort(shaded.transmittance[0])) >= -TOL.float64_far)


@pytest.mark.parametrize("radius", [1e-4, 50.0])
def test_particles_far_smaller_or_larger_than_a_texel(ctx, radius):
    rng = np.random.default_rng(1)
    cloud = Cloud.from_arrays("odd", rng.normal(size=(200, 3)), radius)
    image, shaded = render(ctx, cloud, ModelParams(), [0.3, 0.4, 0.8])
    assert np.isfinite(image).all() and np.isfinite(shaded.transmittance).all()
    assert 0.0 <= shaded.transmittance.min() and shaded.transmittance.max() <= 1.0 + TOL.float32


def light(direction) -> Light:
    d = np.asarray(direction, dtype=np.float64)
    return Light("sun", "", d / np.linalg.norm(d), np.ones(3))


def in_range(image: np.ndarray, shaded) -> None:
    """What holds for every case: finite, alpha and I within [0, 1], colour ≥ 0."""
    assert np.isfinite(image).all() and np.isfinite(shaded.lit).all()
    assert np.isfinite(shaded.transmittance).all()
    assert shaded.transmittance.min() >= 0.0 and shaded.transmittance.max() <= 1.0 + TOL.float32
    assert image[..., 3].min() >= 0.0 and image[..., 3].max() <= 1.0 + TOL.float32
    assert image[..., :3].min() >= 0.0


def test_a_very_dense_cloud_saturates_without_overflow(ctx):
    """Deep stacks: 4000 puffs within one puff's radius. Alpha → 1, I → 0, nothing leaves range."""
    rng = np.random.default_rng(2)
    cloud = Cloud.from_arrays("dense", rng.normal(size=(4000, 3)) * 0.05, 0.5)
    image, shaded = render(ctx, cloud, ModelParams(), [0.2, 0.3, 0.9])
    in_range(image, shaded)
    assert image[..., 3].max() > 0.999  # 1 − Π(1 − s): thousands of layers of s ≤ 0.4
    # Far down the stack almost no light is left (the last tenth in light order).
    assert np.sort(shaded.transmittance[0])[: 400].max() < 0.05


def test_a_very_sparse_cloud_is_unshadowed(ctx):
    """Puffs 100 radii apart: each I is nearly the unshadowed I0 = 1, each alpha a lone puff's."""
    grid = np.stack(np.meshgrid(np.arange(6), np.arange(6), indexing="ij"), -1).reshape(-1, 2)
    positions = np.column_stack([grid[:, 0], np.zeros(len(grid)), grid[:, 1]]) * 100.0
    cloud = Cloud.from_arrays("sparse", positions, 1.0)
    image, shaded = render(ctx, cloud, ModelParams(), [0, 1, 0], size=512)
    in_range(image, shaded)
    assert shaded.transmittance.min() > 0.97  # the read patch mostly sees clear buffer
    # No two puffs overlap on screen:
    assert image[..., 3].max() <= ModelParams().splat_peak + TOL.eye_pass_atol


def test_particles_on_a_line_along_the_light(ctx):
    """A column along the light, each puff exactly behind the last: the method still matches the
    oracle. (I is not monotone down the column: deeper read patches are wider and take in
    unshadowed buffer around the column, as the paper defines them.)"""
    from cloudbake.reference.light_pass import light_pass_oracle

    positions = np.column_stack([np.zeros(40), -np.arange(40) * 0.2, np.zeros(40)])
    cloud = Cloud.from_arrays("column", positions, 0.5)
    image, shaded = render(ctx, cloud, ModelParams(), [1, 0, 0])
    in_range(image, shaded)
    transmittance = shaded.transmittance[0]  # SUN travels −y: particle 0 is nearest the light
    assert transmittance[0] == pytest.approx(1.0, abs=TOL.float32) and transmittance[1] < 0.95
    expected = light_pass_oracle(cloud, SUN, ModelParams())
    np.testing.assert_allclose(transmittance, expected, rtol=TOL.light_pass_rtol, atol=0)


@pytest.mark.parametrize("direction", [[1, 0, 0], [0, 1, 0], [0.6, 0.0, 0.8]])
def test_particles_on_a_plane_seen_edge_on_and_face_on(ctx, direction):
    """A flat sheet (y = 0) seen in its own plane, from above, and edge-on at an angle."""
    rng = np.random.default_rng(3)
    xz = rng.uniform(-2.0, 2.0, (500, 2))
    cloud = Cloud.from_arrays("sheet", np.column_stack([xz[:, 0], np.zeros(500), xz[:, 1]]), 0.2)
    image, shaded = render(ctx, cloud, ModelParams(), direction)
    in_range(image, shaded)
    assert image[..., 3].max() > 0.3  # the sheet is drawn, not lost edge-on


@pytest.mark.parametrize("travel", [[1.0, -1e-6, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0],
                                    [0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [1e-7, -1.0, 0.0]])
def test_grazing_horizontal_and_vertical_light(ctx, travel):
    """Light at or just above the horizon, or parallel to the up vector (straight down, straight
    up, almost straight down): the light camera's up must not degenerate."""
    rng = np.random.default_rng(4)
    cloud = Cloud.from_arrays("blob", rng.normal(size=(300, 3)) * 0.5, 0.2)
    shaded = shade(ctx, cloud, [light(travel)], ModelParams())
    assert np.isfinite(shaded.transmittance).all() and np.isfinite(shaded.lit).all()
    assert 0.0 <= shaded.transmittance.min() < 1.0
    assert shaded.transmittance.max() <= 1.0 + TOL.float32


def test_light_buffer_resolution_error_falls(ctx):
    """I_k converge as the light buffer grows: the change from L to 2L shrinks with L."""
    from cloudbake.shading.light.dispatch import light_pass

    cloud = blob(400, seed=5, radius=0.25)
    values = [light_pass(ctx, cloud, SUN, ModelParams(light_buffer=size)).transmittance
              for size in (16, 32, 64, 128)]
    steps = {f"{16 << i}->{32 << i}": np.abs(b - a).mean()
             for i, (a, b) in enumerate(zip(values[:-1], values[1:], strict=True))}
    ConvergenceCheck("light-buffer refinement").check(steps)


def test_slices_error_is_bounded_and_falls_with_more_slices(ctx):
    """The approximate light pass: its error against exact shrinks as K grows, never > 1."""
    from cloudbake.shading.light.dispatch import light_pass

    cloud = blob(400, seed=6, radius=0.25)
    params = ModelParams(light_buffer=64)
    exact = light_pass(ctx, cloud, SUN, params).transmittance
    errors = {k: np.abs(light_pass(ctx, cloud, SUN, params, "slices", slices=k).transmittance
                        - exact).mean() for k in (2, 8, 32)}
    ConvergenceCheck("slices", ceiling=1.0).check(errors)
    # (One particle per slice is the exact recurrence: tests/test_shading_light_exact.py.)


def test_zero_particles_shade_to_nothing(ctx):
    """An empty cloud in the library is empty output; in a USD stage it is an error naming the
    prim (tests/test_usd_invalid.py::test_empty_points_prim)."""
    empty = Cloud.from_arrays("empty", np.zeros((0, 3)), np.zeros(0))
    shaded = shade(ctx, empty, [SUN], ModelParams())
    assert shaded.transmittance.shape == (1, 0) and shaded.lit.shape[1] == 0
    from cloudbake.reference.light_pass import light_pass_oracle

    assert light_pass_oracle(empty, SUN, ModelParams()).shape == (0,)


@pytest.mark.parametrize("near_radii", [0.5, 1e-6])
def test_viewpoint_inside_the_bounding_sphere(near_radii):
    """An impostor cannot be seen from inside its sphere (the engine draws the particles): the
    zoom rule is taken at the surface, says so, and the tile stays bounded."""
    from cloudbake.views.metrics import choose_tile

    radius = 250.0
    inside = choose_tile(radius, near_distance=near_radii * radius)
    surface = choose_tile(radius, near_distance=radius)
    assert inside.inside_sphere and not surface.inside_sphere
    assert inside.cell == surface.cell and inside.near_distance == radius
    assert np.isfinite(inside.zoom_error) and inside.cell <= inside.max_atlas // 16
