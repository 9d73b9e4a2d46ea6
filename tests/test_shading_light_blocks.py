"""The exact light pass's block sums, dispatch cuts and memory (light/blocks.py, light/exact.py)."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cloudbake.generate import generate
from cloudbake.reference.light_pass import light_pass_oracle
from cloudbake.scene import Cloud, Light
from cloudbake.shading.light.blocks import (
    BLOCK,
    initial_atlas,
    padded_size,
    patch_terms,
    tight_boxes,
)
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.light.exact import dispatch_bounds, exact_light_pass
from cloudbake.shading.light.upload import SortedParticles, sorted_particles
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL


@st.composite
def patches(draw):
    size = draw(st.integers(1, 300))
    x0, x1 = sorted(draw(st.lists(st.integers(0, size), min_size=2, max_size=2, unique=True)))
    y0, y1 = sorted(draw(st.lists(st.integers(0, size), min_size=2, max_size=2, unique=True)))
    return np.array([[x0, x1, y0, y1]], dtype=np.int32)


@settings(max_examples=200, deadline=None)
@given(patches())
def test_the_look_ups_of_a_patch_cover_its_area_once(patch):
    # A block holds B² texels, a column or row run B, a texel 1: together exactly the patch.
    terms = {k: int(v[0]) for k, v in patch_terms(patch).items()}
    area = int((patch[0, 1] - patch[0, 0]) * (patch[0, 3] - patch[0, 2]))
    assert (terms["blocks"] * BLOCK**2 + (terms["columns"] + terms["rows"]) * BLOCK
            + terms["texels"]) == area
    # Edge texels are fewer than two blocks' worth per side, so a big patch is mostly blocks.
    assert terms["texels"] <= (2 * BLOCK - 2) ** 2 or terms["blocks"] == 0


def test_the_initial_atlas_holds_the_sums_of_a_cleared_buffer():
    size = 37  # not a multiple of the block side
    side = padded_size(size)
    atlas = initial_atlas(size).astype(np.float64)
    texels = atlas[:side, :side]
    assert np.all(texels == 1.0)
    runs = texels.reshape(side, side // BLOCK, BLOCK).sum(axis=2)  # [j, m]
    np.testing.assert_array_equal(atlas[:side, side:], runs)
    np.testing.assert_array_equal(atlas[side:, :side], runs.T)
    np.testing.assert_array_equal(atlas[side:, side:], float(BLOCK * BLOCK))


@st.composite
def splats(draw):
    n = draw(st.integers(1, 30))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    size = draw(st.sampled_from([16, 37, 64]))
    xy = rng.uniform(-3.0, size + 3.0, (n, 2))
    rho = rng.uniform(1.0, 6.0, n)
    return size, xy, rho


@settings(max_examples=100, deadline=None)
@given(splats())
def test_a_tight_box_holds_every_texel_centre_inside_its_splat(scene):
    from cloudbake.shading.light.buffer import splat_boxes

    size, xy, rho = scene
    loose = np.stack(splat_boxes(xy[:, 0], xy[:, 1], rho, size), axis=1).astype(np.int32)
    splat = np.zeros((len(rho), 4), dtype=np.float32)
    splat[:, 0:2], splat[:, 2] = xy, rho
    particles = SortedParticles(size, np.arange(len(rho)), np.zeros_like(loose), splat, loose,
                                np.zeros(len(rho), dtype=np.float32))
    tight = tight_boxes(particles)
    centres = np.arange(size) + 0.5
    for k in range(len(rho)):
        x, y, r = (float(v) for v in splat[k, :3])  # the float32 values the shader sees
        inside = np.hypot(centres[None, :] - x, centres[:, None] - y) < r  # [j, i]
        jj, ii = np.nonzero(inside)
        i0, i1, j0, j1 = tight[k]
        assert loose[k, 0] <= i0 <= i1 <= loose[k, 1] and loose[k, 2] <= j0 <= j1 <= loose[k, 3]
        assert np.all((ii >= i0) & (ii < i1) & (jj >= j0) & (jj < j1))


def dense_cumulus(count: int) -> tuple[Cloud, object]:
    """The generator's cumulus with puffs 1.6× larger and albedo 0.3: I falls below 1e-3."""
    clouds, lights = generate("cumulus", 11, count)
    cloud = Cloud.from_arrays("dense", clouds[0].positions, clouds[0].radii * 1.6, albedo=0.3)
    return cloud, lights[0]


def test_exact_matches_the_oracle_on_a_dense_ten_thousand_particle_cloud(ctx):
    cloud, sun = dense_cumulus(10_000)
    params = ModelParams()  # the default 256² light buffer: patches of ~1800 texels
    expected = light_pass_oracle(cloud, sun, params)
    assert expected.min() < 1e-3  # it really is deep
    result = light_pass(ctx, cloud, sun, params, "exact")
    np.testing.assert_allclose(result.transmittance, expected, rtol=TOL.light_pass_rtol, atol=0)


def test_cutting_the_pass_into_many_dispatches_changes_no_bit(ctx):
    cloud, sun = dense_cumulus(600)
    particles = sorted_particles(cloud, sun, ModelParams(light_buffer=64))
    whole, _, _ = exact_light_pass(ctx, particles)
    budget = 200  # a few particles per dispatch
    assert len(dispatch_bounds(particles.patches, tight_boxes(particles), budget=budget)) > 60
    cut, _, _ = exact_light_pass(ctx, particles, budget=budget)
    assert cut.tobytes() == whole.tobytes()


class AllocationLog:
    """A context that forwards everything and adds up the bytes of textures and buffers made."""

    def __init__(self, ctx):
        self._ctx = ctx
        self.bytes = 0

    def __getattr__(self, name):
        return getattr(self._ctx, name)

    def texture(self, size, components, data=None, *, dtype="f1", **kwargs):
        self.bytes += size[0] * size[1] * components * int(dtype[1])
        return self._ctx.texture(size, components, data, dtype=dtype, **kwargs)

    def buffer(self, data=None, *, reserve=0, **kwargs):
        self.bytes += reserve if data is None else len(memoryview(data).cast("B"))
        return self._ctx.buffer(data, reserve=reserve, **kwargs)


def test_device_memory_is_the_buffer_plus_a_constant_per_particle(ctx):
    params = ModelParams(light_buffer=64)
    side = padded_size(64)
    fixed = (side + side // BLOCK) ** 2 * 4 + 8 * 4  # the atlas and the partial sums
    per_particle = []
    for count in (1000, 4000, 16000):
        clouds, lights = generate("cumulus", 2, count)
        particles = sorted_particles(clouds[0], lights[0], params)
        log = AllocationLog(ctx)
        exact_light_pass(log, particles)
        per_particle.append((log.bytes - fixed) / count)
    # A 48-byte record and a 4-byte result each, the record rows rounded up to a power of two.
    assert all(52 <= b <= 2 * 52 + 1 for b in per_particle), per_particle
    assert max(per_particle) - min(per_particle) < 1.0, per_particle



FIXTURE_OK = [HealthCheck.function_scoped_fixture]  # the GL context is the same in every example


@settings(max_examples=12, deadline=None, suppress_health_check=FIXTURE_OK)
@given(st.sampled_from([5, 13, 37, 50, 83]), st.integers(0, 2**31 - 1))
def test_exact_matches_the_oracle_when_the_buffer_is_not_whole_blocks(ctx, size, seed):
    # Splats reach the buffer's last, partial block and its padding texels.
    rng = np.random.default_rng(seed)
    n = 60
    cloud = Cloud.from_arrays("edge", rng.normal(size=(n, 3)) * np.array([1.0, 0.4, 1.0]),
                              rng.uniform(0.2, 0.9, n), albedo=rng.uniform(0.3, 1.0, n))
    direction = rng.normal(size=3)
    light = Light("l", "", direction / np.linalg.norm(direction), np.ones(3))
    params = ModelParams(light_buffer=size)
    expected = light_pass_oracle(cloud, light, params)
    result = light_pass(ctx, cloud, light, params, "exact")
    np.testing.assert_allclose(result.transmittance, expected, rtol=TOL.light_pass_rtol, atol=0)

