"""The voxelised density (cloudbake.reference.density) against the splats it stands for."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.reference.density import (
    VOXEL_ALPHA_COEFF,
    radial_extinction_table,
    resolution_for,
    voxelize,
)
from cloudbake.reference.kernel import peak_opacity, splat_profile
from cloudbake.reference.transmittance import alpha_image, optical_depth_along, optical_depth_image
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up


def forward_abel(table: np.ndarray, f: float, steps: int = 100_000) -> float:
    """∫ σ along a chord at impact f (radius 1), by the midpoint rule on the table."""
    half = np.sqrt(1.0 - f * f)
    z = (np.arange(steps) + 0.5) * (half / steps)
    u = np.linspace(0.0, 1.0, table.size)
    return 2.0 * float(np.interp(np.hypot(f, z), u, table).sum()) * (half / steps)


@pytest.mark.parametrize("peak", [0.05, 0.4, 0.9])
def test_radial_density_integrates_to_the_splat_optical_depth(peak):
    table = radial_extinction_table(peak)
    for f in (0.0, 0.2, 0.5, 0.8, 0.97):
        splat = peak * (2 * f**3 - 3 * f**2 + 1)
        assert forward_abel(table, f) == pytest.approx(-np.log1p(-splat), rel=TOL.quadrature_rtol,
                                                   abs=TOL.quadrature_atol)


def test_small_peak_density_matches_the_closed_form_linear_kernel():
    peak = 1e-6
    u = np.linspace(0.0, 1.0, 1025)[1:-1]
    span = np.sqrt(1 - u * u)
    closed = 6 / np.pi * (span / 2 - u * u / 2 * np.log((1 + span) / u))
    np.testing.assert_allclose(radial_extinction_table(peak)[1:-1] / peak, closed,
                               rtol=TOL.linear_limit_rtol, atol=TOL.linear_limit_atol)


def random_direction(rng: np.random.Generator) -> np.ndarray:
    d = rng.normal(size=3)
    return d / np.linalg.norm(d)


def clouds(rng: np.random.Generator):
    yield Cloud.from_arrays("single", [[0.1, 0.2, 0.3]], [1.0])
    for n in (3, 6):
        yield Cloud.from_arrays(f"cluster{n}", rng.normal(size=(n, 3)) * 0.7,
                                rng.uniform(0.5, 1.0, n))


def voxel_alpha_error(cloud, params, voxels_per_radius, direction, size=40) -> float:
    grid = voxelize(cloud, params, resolution_for(cloud, voxels_per_radius, cap=10_000))
    up = frame_up(direction)
    marched = 1.0 - np.exp(-optical_depth_image(grid, direction, up, size))
    return float(np.abs(marched - alpha_image(cloud, params, direction, up, size)).max())


@pytest.mark.parametrize("peak", [0.4, 0.95])
def test_voxelised_alpha_reproduces_the_splat_alpha_within_the_bound(peak):
    rng = np.random.default_rng(11)
    params = ModelParams(splat_peak=peak)
    for cloud in clouds(rng):
        for voxels_per_radius in (4, 8):
            error = voxel_alpha_error(cloud, params, voxels_per_radius, random_direction(rng))
            bound = VOXEL_ALPHA_COEFF / voxels_per_radius**2
            assert error <= bound, (cloud.name, voxels_per_radius, error)


def test_voxelisation_error_falls_as_the_square_of_the_voxel_size():
    rng = np.random.default_rng(5)
    cloud = Cloud.from_arrays("c", rng.normal(size=(4, 3)) * 0.6, rng.uniform(0.6, 1.0, 4))
    direction = random_direction(rng)
    coarse = voxel_alpha_error(cloud, ModelParams(), 3, direction)
    fine = voxel_alpha_error(cloud, ModelParams(), 6, direction)
    assert fine < coarse / 3.0  # second order: ideally a factor 4


@pytest.mark.parametrize("peak", [0.4, 0.95])
def test_optical_depth_from_a_point_is_the_splats_chord(peak):
    # One particle: from outside through it, the whole chord's −ln(1 − α) at that impact; from
    # its centre, half the centre's (symmetry) in any direction; leaving it, nothing.
    params = ModelParams(splat_peak=peak)
    cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], [1.0])
    grid = voxelize(cloud, params, 64)
    a = float(peak_opacity(cloud, params)[0])
    impact = 0.5
    whole = -np.log1p(-a * splat_profile(np.array([0.0, impact])))
    rng = np.random.default_rng(2)
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    side = np.cross(d, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    got = optical_depth_along(grid, np.array([[0.0, 0.0, 0.0], -2.0 * d, impact * side - 2.0 * d,
                                              2.0 * d]), d)
    voxel = 2.0 / 64  # the grid's voxel against a radius of 1: its trilinear tent's blur
    np.testing.assert_allclose(got[:3], [0.5 * whole[0], whole[0], whole[1]],
                               rtol=VOXEL_ALPHA_COEFF * voxel**2 * 4)
    assert got[3] == 0.0


def test_overlapping_particles_add_their_density():
    params = ModelParams()
    one = voxelize(Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], [1.0]), params, 24)
    three = voxelize(Cloud.from_arrays("three", [[0.0, 0.0, 0.0]] * 3, [1.0] * 3), params, 24)
    np.testing.assert_allclose(three.sigma_t, 3.0 * one.sigma_t, rtol=TOL.float32)


def test_grid_is_non_negative_zero_on_its_faces_and_bounds_every_particle():
    rng = np.random.default_rng(2)
    cloud = Cloud.from_arrays("c", rng.normal(size=(10, 3)), rng.uniform(0.2, 0.9, 10))
    grid = voxelize(cloud, ModelParams(), 32)
    s = grid.sigma_t
    assert s.dtype == np.float32 and np.all(np.isfinite(s)) and s.min() >= 0.0
    for face in (s[0], s[-1], s[:, 0], s[:, -1], s[:, :, 0], s[:, :, -1]):
        assert not face.any()
    assert np.all(grid.lo <= (cloud.positions - cloud.radii[:, None]).min(axis=0))
    assert np.all(grid.hi >= (cloud.positions + cloud.radii[:, None]).max(axis=0))
    # Voxels are cubes; the longest side of the particles' box spans `resolution` of them:
    # here x, from −1 − 0.5 to 11 + 2 (y and z span at most 4).
    two = Cloud.from_arrays("two", [[-1.0, 0.0, 0.0], [11.0, 1.0, -1.0]], [0.5, 2.0])
    assert voxelize(two, ModelParams(), 32).voxel_size == pytest.approx(14.5 / 32)


def test_far_from_the_origin_voxelises_the_same():
    rng = np.random.default_rng(4)
    positions, radii = rng.normal(size=(6, 3)), rng.uniform(0.4, 0.9, 6)
    near = voxelize(Cloud.from_arrays("n", positions, radii), ModelParams(), 32)
    far = voxelize(Cloud.from_arrays("f", positions + 1e5, radii), ModelParams(), 32)
    assert far.sigma_t.shape == near.sigma_t.shape
    np.testing.assert_allclose(far.sigma_t, near.sigma_t, atol=TOL.float32 * near.sigma_t.max())
    np.testing.assert_allclose(far.lo - 1e5, near.lo, atol=TOL.float64_far)


def test_bad_inputs_are_refused():
    with pytest.raises(ValueError):
        voxelize(Cloud.from_arrays("c", [[0.0, 0.0, 0.0]], [1.0]), ModelParams(), 0)
    with pytest.raises(ValueError):
        voxelize(Cloud.from_arrays("c", np.zeros((0, 3)), np.zeros(0)), ModelParams(), 8)
