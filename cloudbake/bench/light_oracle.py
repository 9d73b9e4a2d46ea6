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

`chord_depths` is the same optical depths without a grid, as a light pass could sum them: over
the puffs whose discs (in the plane across the light) cover the particle's centre, binned in
that plane so each particle visits only the 3 × 3 cells around its own, each puff's optical
depth −ln(1 − α(r)) at that impact times the share of its chord on the light's side of the
centre (the inverse-Abel density's, tabulated: `chord_share_table`); the particle's own half
chord included. Exact for the splats' medium where the grid is within its one-voxel blur.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from cloudbake.bench.crossval import CVSet, contrast_slope, view_errors
from cloudbake.bench.radiance import model_images, render_rows, with_albedo
from cloudbake.reference.density import (
    DensityGrid,
    optical_depth_along,
    radial_extinction_table,
    resolution_for,
    voxelize,
)
from cloudbake.reference.kernel import peak_opacity, splat_profile
from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import depth_weights, octave_exponent, octave_weight

#: Single scattering only: octave 0 with no forward in-scatter, the light pass's T itself.
SINGLE = {"octaves": 1, "octave_forward": 0.0}
#: chord_share_table's nodes: impact f = r/R in [0, 1], position v = t/half-chord in [−1, 1].
SHARE_NODES = 257


def chord_share_table(peak: float, nodes: int = SHARE_NODES) -> np.ndarray:
    """(nodes, nodes): for a puff of peak opacity `peak`, the share of the optical depth of its
    chord at impact f (rows, f = linspace(0, 1)) that lies beyond the point v·h along it
    (columns, v = linspace(−1, 1), h = √(1 − f²) the half chord): 1 at v = −1, 0 at v = 1."""
    radial = radial_extinction_table(peak)
    u_nodes = np.linspace(0.0, 1.0, radial.size)
    f = np.linspace(0.0, 1.0, nodes)[:, None]
    v = np.linspace(-1.0, 1.0, 4 * nodes - 3)[None, :]  # 4× finer, then every 4th kept
    t = v * np.sqrt(np.maximum(1.0 - f * f, 0.0))
    sigma = np.interp(np.sqrt(f * f + t * t), u_nodes, radial, right=0.0)
    steps = np.diff(t, axis=1)
    pieces = 0.5 * (sigma[:, 1:] + sigma[:, :-1]) * steps  # trapezoids along the chord
    beyond = np.concatenate([np.cumsum(pieces[:, ::-1], axis=1)[:, ::-1],
                             np.zeros((nodes, 1))], axis=1)
    total = beyond[:, :1]
    share = np.divide(beyond, total, out=np.zeros_like(beyond), where=total > 0.0)
    share[total[:, 0] <= 0.0] = (v[0] < 0.0) * 1.0  # f = 1: a chord of no length, a step
    return share[:, ::4]


def _bilinear(table: np.ndarray, f: np.ndarray, v: np.ndarray) -> np.ndarray:
    n = table.shape[0] - 1
    x, y = np.clip(f, 0.0, 1.0) * n, (np.clip(v, -1.0, 1.0) + 1.0) * 0.5 * n
    i, j = np.minimum(x.astype(np.int64), n - 1), np.minimum(y.astype(np.int64), n - 1)
    fx, fy = x - i, y - j
    top = table[i, j] * (1.0 - fy) + table[i, j + 1] * fy
    bottom = table[i + 1, j] * (1.0 - fy) + table[i + 1, j + 1] * fy
    return top * (1.0 - fx) + bottom * fx


def chord_depths(cloud: Cloud, params: ModelParams, towards: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """((n,) optical depth from each particle's centre towards the unit direction `towards`,
    (n,) that of the whole line through it): the splats' medium summed by chord shares."""
    d = np.asarray(towards, dtype=np.float64)
    d = d / np.linalg.norm(d)
    e1 = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    centres, radii = np.asarray(cloud.positions, np.float64), np.asarray(cloud.radii, np.float64)
    peaks = peak_opacity(cloud, params)
    n = len(centres)
    plane = np.stack([centres @ e1, centres @ e2], axis=1)
    size = float(radii.max()) if n else 1.0
    cells = np.floor((plane - plane.min(axis=0)) / size).astype(np.int64) + 1
    width = int(cells[:, 1].max()) + 2 if n else 1
    key = cells[:, 0] * width + cells[:, 1]
    order = np.argsort(key, kind="stable")
    keys = key[order]
    levels = np.unique(peaks)
    tables = {a: chord_share_table(a) for a in levels if a > 0.0}
    towards_depth, line_depth = np.zeros(n), np.zeros(n)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            wanted = key + dx * width + dy
            lo, hi = np.searchsorted(keys, wanted, "left"), np.searchsorted(keys, wanted, "right")
            counts = hi - lo
            k = np.repeat(np.arange(n), counts)
            starts = np.repeat(lo - np.concatenate([[0], np.cumsum(counts)[:-1]]), counts)
            j = order[starts + np.arange(counts.sum())]
            rel = centres[k] - centres[j]
            u = rel @ d
            f = np.sqrt(np.maximum(np.einsum("ij,ij->i", rel, rel) - u * u, 0.0)) / radii[j]
            hit = (f < 1.0) & (peaks[j] > 0.0)
            k, j, u, f = k[hit], j[hit], u[hit], f[hit]
            depth = -np.log1p(-peaks[j] * splat_profile(f))
            half = np.sqrt(np.maximum(1.0 - f * f, 1e-300))
            share = np.zeros(len(j))
            for a, table in tables.items():
                mine = peaks[j] == a
                share[mine] = _bilinear(table, f[mine], u[mine] / (radii[j[mine]] * half[mine]))
            towards_depth += np.bincount(k, depth * share, minlength=n)
            line_depth += np.bincount(k, depth, minlength=n)
    return towards_depth, line_depth


def voxel_rows(cloud: Cloud, light: Light, params: ModelParams, grid: DensityGrid
               ) -> np.ndarray:
    """(K, n, 3): the octaves model's eye-pass rows with the grid's transmittances."""
    towards = -np.asarray(light.direction, dtype=np.float64)
    to_light = optical_depth_along(grid, cloud.positions, towards)
    beyond = optical_depth_along(grid, cloud.positions, -towards)
    return depth_rows(cloud, light, params, to_light, to_light + beyond)


def chord_rows(cloud: Cloud, light: Light, params: ModelParams) -> np.ndarray:
    """(K, n, 3): the same rows with chord_depths' optical depths (no grid)."""
    to_light, line = chord_depths(cloud, params, -np.asarray(light.direction, np.float64))
    return depth_rows(cloud, light, params, to_light, line)


def depth_rows(cloud: Cloud, light: Light, params: ModelParams, to_light: np.ndarray,
               line: np.ndarray) -> np.ndarray:
    """(K, n, 3): the eye-pass rows of optical depths `to_light` (each centre to the light)
    and `line` (the whole line through it), octave i's transmittance exp(−(1 − f)·bⁱ·τ)."""
    forward = 0.0 if params.octave_forward is None else float(params.octave_forward)
    depth = depth_weights(np.exp(-line), params)
    rows = []
    for i in range(int(params.octaves)):
        t = np.exp(-(1.0 - forward) * octave_exponent(params, i) * to_light)
        lit = lit_colors(cloud, [light], t[None], params)[0]
        rows.append(lit if i == 0 else (octave_weight(params, i) * depth)[:, None] * lit)
    return np.stack(rows)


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

