"""Where `octaves`' light goes wrong, asked of its light pass (issue 23, part 3): the model's
own eye pass fed each particle's transmittance through the medium the path tracer renders (the
voxel grid of reference/density.py, marched from the particle's centre towards the sun) in
place of the light pass's (Harris's splats composited in their centres' order, read at each
centre), every other constant as shipped; both against the committed references.

`voxel_rows` is the eye pass's rows (ShadeResult.eye_lit's form) with octave i's transmittance
exp(−(1 − f)·bⁱ·τ_k), τ_k that optical depth: bⁱ the octave's extinction scale, f the forward
factor, which the light buffer applies per splat as a colour 1 − s·(1 − f); the depth weights
from exp(−τ) through the whole cloud, as light/through.py's. `single_rows` is the same for
single scattering alone (K = 1, f = 0: exp(−τ_k)), to judge against a single-scattering path
trace (Mitsuba's volpath at max_depth 2), where the model has nothing to fit.

`chord_rows` is the same with the optical depths the model's own `octave_light = "chords"`
sums (shading/light/chords.py), which tests/test_shading_chords.py holds to the grid's.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from cloudbake.bench.crossval import CVSet, contrast_slope, view_errors
from cloudbake.bench.radiance import model_images, render_rows, with_albedo
from cloudbake.reference.density import DensityGrid, resolution_for, voxelize
from cloudbake.reference.transmittance import optical_depth_along
from cloudbake.scene import Cloud, Light
from cloudbake.shading.light.chords import chord_depths, depth_transmittances
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_lobes

#: Single scattering only: octave 0 with no forward in-scatter, the light pass's T itself.
SINGLE = {"octaves": 1, "octave_forward": 0.0}
def voxel_rows(cloud: Cloud, light: Light, params: ModelParams, grid: DensityGrid
               ) -> np.ndarray:
    """(K, n, 3): the octaves model's eye-pass rows with the grid's transmittances."""
    towards = -np.asarray(light.direction, dtype=np.float64)
    to_light = optical_depth_along(grid, cloud.positions, towards)
    beyond = optical_depth_along(grid, cloud.positions, -towards)
    return depth_rows(cloud, light, params, to_light, to_light + beyond)


def chord_rows(cloud: Cloud, light: Light, params: ModelParams) -> np.ndarray:
    """(K, n, 3): the same rows with shading/light/chords.py's optical depths (no grid)."""
    to_light, line = chord_depths(cloud, params, -np.asarray(light.direction, np.float64))
    return depth_rows(cloud, light, params, to_light, line)


def depth_rows(cloud: Cloud, light: Light, params: ModelParams, to_light: np.ndarray,
               line: np.ndarray) -> np.ndarray:
    """(K, n, 3): the eye-pass rows of optical depths `to_light` (each centre to the light)
    and `line` (the whole line through it), as the model makes them of its chords'."""
    values, through = depth_transmittances(params, to_light, line, int(params.octaves))
    return np.stack(octave_lobes(cloud, light, params, values, through))


def compare(ctx, cvset: CVSet, params: ModelParams, references=None) -> list[dict]:
    """One row per view and light (the light pass's, the grid's): pattern, relative RMS and
    contrast slope against the view's committed reference, or against `references(group)`
    (a list of images per view of the group) where given."""
    rows = []
    for group in cvset.groups:
        grid = voxelize(group.cloud, ModelParams(), resolution_for(group.cloud))
        cloud = with_albedo(group.cloud, params.albedo)
        images = {"light pass": model_images(ctx, group, params)[0],
                  "voxel": render_rows(ctx, cloud, [group.light],
                                       voxel_rows(cloud, group.light, params, grid), params,
                                       group.views),
                  "chords": render_rows(ctx, cloud, [group.light],
                                        chord_rows(cloud, group.light, params), params,
                                        group.views)}
        wanted = [v.image for v in group.views] if references is None else references(group,
                                                                                        grid)
        for light, made in images.items():
            for item, image, reference in zip(group.views, made, wanted, strict=True):
                errors = view_errors(image, np.asarray(reference, np.float64), flip=False)
                rows.append({"light": light, "view": item.view.view, "label": item.view.label,
                             "character": item.record["character"],
                             "pattern": errors["pattern"], "rel_rms": errors["rel_rms"],
                             "contrast": contrast_slope(image, reference)})
    return rows


def single_scattering(params: ModelParams) -> ModelParams:
    """`params` (the octaves model's) as single scattering alone."""
    return dataclasses.replace(params, **SINGLE)


def summary(rows: list[dict], key: str) -> list[dict]:
    """Per light and value of `key`: √ mean pattern² and the median contrast slope."""
    out = []
    for value in sorted({r[key] for r in rows}):
        for light in dict.fromkeys(r["light"] for r in rows):
            mine = [r for r in rows if r["light"] == light and r[key] == value]
            slopes = [r["contrast"] for r in mine if r["contrast"] is not None]
            out.append({key: value, "light": light, "views": len(mine),
                        "pattern": float(np.sqrt(np.mean([r["pattern"] ** 2 for r in mine]))),
                        "contrast": float(np.median(slopes)) if slopes else None})
    return out

