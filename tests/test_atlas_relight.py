"""Six-way maps against plain bakes: a frame relit along one of its axes is the bake lit from
there; relit views under seeded random suns are close to bakes with those suns (the oracle is
the colour atlas of shade() + render_atlas, code the six-way eye pass does not share)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.relight import relight, relight_frame
from cloudbake.atlas.runtime import frame_image, frame_rects, reconstruct
from cloudbake.atlas.sixway import FAST_MAX_TOLERANCE, FAST_RMS_TOLERANCE, NEGATIVE, POSITIVE
from cloudbake.scene import Cloud, Light
from cloudbake.shading.frames import frame_ups, render_atlas
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.shading.sixway.axes import AXES, axis_light_directions, sixway_basis
from cloudbake.shading.sixway.render import render_sixway
from cloudbake.tolerances import TOL
from cloudbake.views.layouts import make_layout
from tests.clouds import cumulus_cloud, random_directions, synthetic_manifest

PARAMS = ModelParams()
LAYOUT = make_layout("octahedral", 4)
ATLAS = AtlasLayout(4, 4, 32, 4)
#: Relit views against plain bakes under random suns (RMS of premultiplied RGBA over a view):
#: the six-way formula's own error (T is a quadratic blend of six lights; the self-shadowing is
#: not), measured 0.0103 (exact) and 0.0102 (fast) at most on this cloud (llvmpipe); 3× margin.
RANDOM_SUN_RMS = 0.03


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)))


def _plain(ctx, cloud, light: Light) -> np.ndarray:
    shaded = shade(ctx, cloud, [light], PARAMS)
    return render_atlas(ctx, cloud, [light], shaded.lit, PARAMS, LAYOUT, ATLAS)


def _maps(ctx, cloud, route: str) -> dict[str, np.ndarray]:
    return render_sixway(ctx, cloud, PARAMS, LAYOUT, ATLAS, route=route)


@pytest.fixture
def cloud():
    return cumulus_cloud(300, seed=3)


def _axis_errors(ctx, cloud, maps, frame) -> list[float]:
    """Per axis of `frame`: the relit frame's largest difference from the plain bake."""
    manifest = synthetic_manifest(LAYOUT, ATLAS)
    rect = frame_rects(manifest)[frame]
    direction = LAYOUT.frame_directions()[frame]
    basis = sixway_basis(direction, frame_ups(LAYOUT)[frame])
    colour = np.array([1.3, 0.9, 0.6])
    errors = []
    for travel in axis_light_directions(basis):
        plain = frame_image(_plain(ctx, cloud, Light("l", "", travel, colour)), rect)
        relit = relight(maps[POSITIVE], maps[NEGATIVE], manifest, travel, colour, frame=frame,
                        ambient=PARAMS.ambient)
        errors.append(float(np.abs(relit - plain).max()))
    return errors


def test_a_frame_relit_along_its_axes_is_the_plain_bake_exact_route(ctx, cloud):
    maps = _maps(ctx, cloud, "exact")
    for frame in ((0, 1), (1, 2), (3, 3)):
        errors = _axis_errors(ctx, cloud, maps, frame)
        assert max(errors) < TOL.eye_pass_atol, dict(zip(AXES, errors, strict=True))


def test_a_frame_relit_along_its_axes_is_the_plain_bake_fast_route(ctx, cloud):
    maps = _maps(ctx, cloud, "fast")
    errors = _axis_errors(ctx, cloud, maps, (1, 1))
    assert max(errors) < FAST_MAX_TOLERANCE, dict(zip(AXES, errors, strict=True))
    # Not the exact maps by accident: the interpolation leaves a visible difference.
    assert max(errors) > TOL.eye_pass_atol


def test_a_tinted_cloud_relit_with_its_tint_as_base_colour_is_its_plain_bake(ctx):
    """The maps leave the tint out (one channel per light); the engine's base colour puts it
    back: exact for a cloud of one tint."""
    tint = np.array([1.0, 0.8, 0.55])
    tinted = replace(cumulus_cloud(300, seed=3), tint=np.tile(tint, (300, 1)))
    maps = _maps(ctx, tinted, "exact")
    manifest = synthetic_manifest(LAYOUT, ATLAS)
    frame = (1, 2)
    basis = sixway_basis(LAYOUT.frame_directions()[frame], frame_ups(LAYOUT)[frame])
    travel = axis_light_directions(basis)[1]  # from +y, the frame's top
    plain = frame_image(_plain(ctx, tinted, Light("l", "", travel, np.ones(3))),
                        frame_rects(manifest)[frame])
    relit = relight(maps[POSITIVE], maps[NEGATIVE], manifest, travel, frame=frame,
                    ambient=PARAMS.ambient, base_colour=tint)
    assert np.abs(relit - plain).max() < TOL.eye_pass_atol
    assert np.abs(plain[..., 0] - plain[..., 2]).max() > 0.05  # it is tinted


def test_fast_maps_are_within_the_documented_tolerance_of_exact(ctx, cloud):
    fast, exact = _maps(ctx, cloud, "fast"), _maps(ctx, cloud, "exact")
    for name in (POSITIVE, NEGATIVE):
        print(name, "rms", _rms(fast[name], exact[name]),
              "max", float(np.abs(fast[name] - exact[name]).max()))
        assert _rms(fast[name], exact[name]) < FAST_RMS_TOLERANCE
        assert float(np.abs(fast[name] - exact[name]).max()) < FAST_MAX_TOLERANCE


@pytest.mark.parametrize("supersample", [1, 2])
def test_opacity_is_the_colour_atlas_opacity_and_the_emissive_mask_is_zero(ctx, cloud,
                                                                          supersample):
    maps = render_sixway(ctx, cloud, PARAMS, LAYOUT, ATLAS, route="exact",
                         supersample=supersample)
    light = Light("l", "", np.array([0.0, -1.0, 0.0]), np.ones(3))
    atlas = render_atlas(ctx, cloud, [light], shade(ctx, cloud, [light], PARAMS).lit, PARAMS,
                         LAYOUT, ATLAS, supersample)
    assert np.abs(maps[POSITIVE][..., 3] - atlas[..., 3]).max() < TOL.eye_pass_atol
    assert atlas[..., 3].max() > 0.5  # the cloud is there
    assert not maps[NEGATIVE][..., 3].any()


@pytest.mark.parametrize("route", ["exact", "fast"])
def test_relit_views_under_random_suns_are_close_to_plain_bakes(ctx, cloud, route):
    maps = _maps(ctx, cloud, route)
    manifest = synthetic_manifest(LAYOUT, ATLAS)
    suns = random_directions(4, seed=15, upper=False)
    views = random_directions(3, seed=16, upper=False)
    colours = np.random.default_rng(17).uniform(0.5, 1.5, (4, 3))
    errors = []
    for sun, colour in zip(suns, colours, strict=True):
        plain = _plain(ctx, cloud, Light("sun", "", sun, colour))
        for view in views:
            relit = relight(maps[POSITIVE], maps[NEGATIVE], manifest, sun, colour, view=view,
                            ambient=PARAMS.ambient)
            errors.append(_rms(relit, reconstruct(plain, manifest, view)))
    print(f"{route}: relit vs plain RMS mean {np.mean(errors):.4f} max {np.max(errors):.4f}")
    assert max(errors) < RANDOM_SUN_RMS


def test_the_six_way_formula_by_hand():
    positive = np.array([[[0.2, 0.4, 0.6, 0.8]]])
    negative = np.array([[[0.1, 0.3, 0.5, 0.0]]])
    basis = np.eye(3)
    # Travelling along −(x + y)/√2: towards the light d = (1, 1, 0)/√2, weights from positive.
    lit = relight_frame(positive, negative, basis, -np.array([1.0, 1.0, 0.0]), (2.0, 1.0, 1.0),
                        ambient=0.5)
    t = 0.5 * 0.2 + 0.5 * 0.4
    assert np.allclose(lit[0, 0], [2 * t + 0.4, t + 0.4, t + 0.4, 0.8], atol=TOL.float64)
    # From below and in front (towards −y, −z): the negative map's bottom and front.
    d = np.array([0.0, -0.6, -0.8])
    lit = relight_frame(positive, negative, basis, -d, ambient=0.0)
    assert np.allclose(lit[0, 0, :3], 0.36 * 0.3 + 0.64 * 0.5, atol=TOL.float64)


def _ball(count: int, seed: int) -> Cloud:
    """A thick uniform ball of particles: self-shadowing darkens the side away from a light."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(count, 3))
    d *= (300.0 * rng.uniform(0.0, 1.0, count) ** (1 / 3) / np.linalg.norm(d, axis=1))[:, None]
    return Cloud.from_arrays("ball", d, 40.0)


def test_the_maps_follow_the_six_way_convention(ctx):
    """Lit from the right, the frame's right half is brighter than lit from the left, and the
    other way round; likewise top and bottom (row 0 is the top): independent of the code."""
    maps = _maps(ctx, _ball(1500, seed=5), "exact")
    manifest = synthetic_manifest(LAYOUT, ATLAS)
    for frame in ((1, 1), (0, 2)):
        positive = frame_image(maps[POSITIVE], frame_rects(manifest)[frame])
        negative = frame_image(maps[NEGATIVE], frame_rects(manifest)[frame])
        half = positive.shape[1] // 2
        right, left = positive[..., 0], negative[..., 0]  # +x, −x
        assert right[:, half:].sum() > 1.1 * left[:, half:].sum()
        assert left[:, :half].sum() > 1.1 * right[:, :half].sum()
        top, bottom = positive[..., 1], negative[..., 1]  # +y, −y
        assert top[:half].sum() > 1.1 * bottom[:half].sum()
        assert bottom[half:].sum() > 1.1 * top[half:].sum()
        # Lit from the back (against the light): Rayleigh's forward peak, p(0) = 2 p(90°),
        # brightens the thin rim; lit from the front the rim gets p(180°) = p(0) too.
        assert positive[..., 2].sum() > 0 and negative[..., 2].sum() > 0
