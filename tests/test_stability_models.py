"""Where methods fail, for every model (#23's stability cases): optical depth from very thin to
very thick, a sun 5° above the horizon, and a cloud seen from straight below or above, at a
real cloud's scale (a kilometre across, puffs of tens of metres). What must hold in each case
is what tests/test_stability.py asks of the default model: finite, alpha and the light reaching
each particle within [0, 1], colour never negative, and the cloud drawn."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import MODELS, ModelParams
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up
from tests.clouds import cumulus_cloud


def sun_at(elevation_deg: float, azimuth_deg: float = 30.0) -> Light:
    """A white sun `elevation_deg` above the horizon (y up); the light travels down to it."""
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    towards_sun = np.array([math.cos(e) * math.cos(a), math.sin(e), math.cos(e) * math.sin(a)])
    return Light("sun", "", -towards_sun, np.ones(3))


def look(ctx, cloud: Cloud, light: Light, params: ModelParams, direction, size: int = 64):
    """(the eye pass's image from `direction`, the light pass) with every row the model sums."""
    shaded = shade(ctx, cloud, [light], params)
    d = np.asarray(direction, dtype=np.float64)
    d /= np.linalg.norm(d)
    eye = EyePass(ctx, cloud, [light], shaded.eye_lit, params)
    try:
        with FloatTarget(ctx, size) as target:
            target.clear()
            eye.render(target, (0, 0, size, size), d, frame_up(d))
            image = target.read(bottom_up=True).copy()
    finally:
        eye.release()
    return image, shaded


def in_range(image: np.ndarray, shaded) -> None:
    assert np.isfinite(image).all()
    assert np.isfinite(shaded.lit).all() and np.isfinite(shaded.eye_lit).all()
    assert np.isfinite(shaded.transmittance).all()
    assert shaded.transmittance.min() >= 0.0
    assert shaded.transmittance.max() <= 1.0 + TOL.float32
    assert image[..., 3].min() >= 0.0 and image[..., 3].max() <= 1.0 + TOL.float32
    assert image[..., :3].min() >= 0.0 and shaded.eye_lit.min() >= 0.0


MODEL_NAMES = sorted(MODELS)
#: Models whose light pass casts no shadow (shading/model.py, above MODELS: calibrated's
#: splat colour factor p(0)·scatter is capped at 1, so every particle sees the whole sun).
SHADOWLESS = {"calibrated"}


def shadows(shaded, model: str, darkest: float) -> None:
    """Some particle sees at most `darkest` of the sun; for a shadowless model, each sees all."""
    if model in SHADOWLESS:
        assert np.all(shaded.transmittance == 1.0)
    else:
        assert shaded.transmittance.min() < darkest


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_very_thin_a_wisp_of_faint_puffs_is_all_but_unshadowed(ctx, model):
    """Optical depth → 0: puffs a tenth as opaque as the default, far apart."""
    rng = np.random.default_rng(11)
    cloud = Cloud.from_arrays("wisp", rng.uniform(-1000.0, 1000.0, (300, 3)) * [1, 0.05, 1],
                              12.0)
    params = ModelParams.named(model, splat_peak=0.04)
    image, shaded = look(ctx, cloud, sun_at(40.0), params, [0.2, 0.9, 0.3])
    in_range(image, shaded)
    assert shaded.transmittance.min() > 0.9
    assert 0.0 < image[..., 3].max() <= 0.2


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_very_thick_thousands_of_puffs_in_one_saturate_without_overflow(ctx, model):
    """Optical depth → ∞: 4000 puffs of 200 m within 40 m of the centre."""
    rng = np.random.default_rng(12)
    cloud = Cloud.from_arrays("dense", rng.normal(size=(4000, 3)) * 20.0, 200.0)
    image, shaded = look(ctx, cloud, sun_at(40.0), ModelParams.named(model), [0.2, 0.3, 0.9])
    in_range(image, shaded)
    assert image[..., 3].max() > 0.999
    if model not in SHADOWLESS:  # far down the stack (its last tenth) almost no light is left
        assert np.sort(shaded.transmittance[0])[:400].max() < 0.05
    shadows(shaded, model, 0.05)


@pytest.mark.parametrize("model", MODEL_NAMES)
@pytest.mark.parametrize("elevation", [5.0, 85.0])
@pytest.mark.parametrize("direction", [[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.3, -0.95, 0.0]],
                         ids=["from straight below", "from straight above", "from below"])
def test_a_kilometre_cumulus_under_a_low_or_high_sun_from_below_and_above(ctx, model,
                                                                          elevation, direction):
    cloud = cumulus_cloud(600, seed=5, size=1000.0)
    image, shaded = look(ctx, cloud, sun_at(elevation), ModelParams.named(model), direction)
    in_range(image, shaded)
    assert image[..., 3].max() > 0.3  # the cloud is in the frame
    assert image[..., :3].max() > 0.0  # and lit
    shadows(shaded, model, 0.9)  # some puffs are shadowed by others


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_a_sun_on_the_horizon_lights_the_near_side_most(ctx, model):
    """Sun 5° up, from +x: the puffs nearest it (largest x) see more of it than the farthest."""
    cloud = cumulus_cloud(600, seed=6, size=1000.0)
    _, shaded = look(ctx, cloud, sun_at(5.0, azimuth_deg=0.0), ModelParams.named(model),
                     [0.0, 0.0, 1.0])
    x = cloud.positions[:, 0]
    near, far = x > np.quantile(x, 0.9), x < np.quantile(x, 0.1)
    if model in SHADOWLESS:
        shadows(shaded, model, 0.0)
    else:
        assert shaded.transmittance[0][near].mean() > shaded.transmittance[0][far].mean()
