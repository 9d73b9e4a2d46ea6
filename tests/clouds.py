"""Test clouds and bakes shared by several test modules."""

from __future__ import annotations

import numpy as np

from cloudbake.scene import Cloud


def cumulus_cloud(count: int, seed: int = 0, size: float = 1000.0) -> Cloud:
    """A small cumulus-like test cloud: a few overlapping gaussian blobs, radii ≈ size/15.

    Its `size` sets the cloud's extent (the generator's clouds are ~1 km).
    """
    rng = np.random.default_rng(seed)
    blobs = 5
    centres = rng.uniform(-0.5, 0.5, (blobs, 3)) * np.array([0.5, 0.15, 0.3]) * size
    sigma = rng.uniform(0.08, 0.14, blobs) * size
    member = rng.integers(0, blobs, count)
    spread = rng.normal(size=(count, 3)) * np.array([1.0, 0.7, 1.0])
    positions = centres[member] + spread * sigma[member, None]
    radii = size / 15.0 * rng.uniform(0.6, 1.4, count)
    return Cloud.from_arrays("cumulus", positions, radii)


def synthetic_manifest(layout, atlas) -> dict:
    """The manifest of a unit-sphere cloud "c" baked to `atlas` with `layout` (coverage not
    measured), for tests that fill the atlas themselves."""
    from cloudbake.atlas.manifest import build_manifest
    from cloudbake.scene import default_sun
    from cloudbake.shading.model import ModelParams
    from cloudbake.views.metrics import Coverage, evaluate_tile

    return build_manifest(
        cloud_name="c",
        cloud_prim="/c",
        centre=np.zeros(3),
        radius=1.0,
        layout=layout,
        atlas=atlas,
        tile=evaluate_tile(atlas.cell, 1.0, gutter=atlas.gutter),
        coverage=Coverage(0.0, 0.0, 0, "not measured"),
        angle_tolerance_deg=9.5,
        lights=[default_sun()],
        model=ModelParams(),
    )


def random_directions(count: int, seed: int, *, upper: bool = True) -> np.ndarray:
    """(count, 3) seeded unit directions, uniform over the sphere or (upper) the hemisphere
    y ≥ 0 that hemi-octahedral layouts cover."""
    d = np.random.default_rng(seed).normal(size=(count, 3))
    if upper:
        d[:, 1] = np.abs(d[:, 1])
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def rect_inside(inner: dict, outer: dict) -> bool:
    """True when rectangle `inner` ({x, y, w, h}) lies within `outer`."""
    return (outer["x"] <= inner["x"] and inner["x"] + inner["w"] <= outer["x"] + outer["w"]
            and outer["y"] <= inner["y"] and inner["y"] + inner["h"] <= outer["y"] + outer["h"])


def rects_overlap(a: dict, b: dict) -> bool:
    """True when rectangles `a` and `b` share any area."""
    return (a["x"] < b["x"] + b["w"] and b["x"] < a["x"] + a["w"]
            and a["y"] < b["y"] + b["h"] and b["y"] < a["y"] + a["h"])


def octaves(k: int, **more):
    """--model octaves with K = k and round constants (the octave tests' model), `more` on top."""
    from cloudbake.shading.model import ModelParams

    constants = dict(octave_contribution=0.5, octave_extinction=0.5, octave_eccentricity=0.5,
                     octave_forward=0.6, octave_depth=1.0, phase="henyey-greenstein", g=0.8,
                     albedo=0.12, ambient=0.0, light_buffer=64)
    return ModelParams.named("octaves", octaves=k, **{**constants, **more})
