"""Fitting `--model octaves` on the fitting third of the reference set (never the held-out).

benchmarks/fit_octaves.py runs it. The eye pass composites linearly in the particles' colours
(their opacities fixed), so for a given light pass (albedo, g, b, c, f, β) a view's image is

    C = ambient·U + Σ_{i<K} aⁱ·O_i,

U the image with ambient 1 and no light, O_i the image of octave i alone (its phase p_i, its
light pass, for i ≥ 1 its depth weights 1 − T^β). The basis U, O_0 … O_3 is rendered once per
light-pass setting; K, a (a ≤ b) and the ambient are then chosen in numpy: for each (K, a) the
ambient ≥ 0 minimising Σ_v ‖C_v − R_v‖² / ‖R_v‖² (every view weighs alike) is one weighted
least-squares step. The light-pass constants (b, c, the light pass's forward factor f and the
depth weights' β, shading/octaves.py) are searched by coordinate descent over the grids below
(benchmarks/fit_octaves.py: three rounds). Octave 0's phase and albedo are not fitted: they are
the medium's single scattering (medium_constants).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from cloudbake.atlas.images import downsample
from cloudbake.bench.radiance import EVAL_DOWNSAMPLE, Group, render_rows, with_albedo
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light.chords import octave_transmittances
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.light.through import through_transmittance
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import depth_weights

K_MAX = 4
GRIDS = {
    "octave_extinction": (0.1, 0.2, 0.3, 0.4, 0.5, 0.55, 0.6, 0.65, 0.7, 0.8),
    "octave_eccentricity": (0.1, 0.25, 0.4, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.9),
    "octave_forward": (0.0, 0.2, 0.4, 0.5, 0.55, 0.6, 0.65, 0.7, 0.8, 0.9),
    "octave_depth": (0.25, 0.35, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 6.0),
}
#: Where the search starts: the previous fit's constants (any point of the grids would do; the
#: descent revisits every value of every grid each round).
START = {"octave_extinction": 0.6, "octave_eccentricity": 0.7, "octave_forward": 0.6,
         "octave_depth": 0.5}


def medium_constants(index: dict) -> dict:
    """Octave 0's constants, fixed by the medium the references render (their index.json),
    not fitted: octave 0 is the single-scattering term. Its phase is the medium's (HG g), and
    its albedo a_m makes a puff's eye-pass colour s·a_m·τ·γ/(4π)·p(θ) (p = 4π·HG) the medium's
    single scattering albedo·(1 − e^(−D))·HG(θ) of a lit puff (s = 1 − e^(−D) by construction
    of the voxel grid, reference/density.py): a_m = albedo / (τ·γ) = 0.9 / 7.2 = 0.125."""
    p = ModelParams()
    return {"g": float(index["g"]),
            "albedo": round(float(index["albedo"]) / (p.extinction * p.solid_angle), 6)}


def octave_params(**constants) -> ModelParams:
    """The octave model with K_MAX octaves and a = b (a does not enter the basis)."""
    b = constants["octave_extinction"]
    return ModelParams.named("octaves", octaves=K_MAX, octave_contribution=b, ambient=0.0,
                             **constants)


def group_basis(ctx, group: Group, params: ModelParams) -> np.ndarray:
    """(K_MAX + 1, views, h, w, 3): U, then O_0 … O_{K_MAX−1}, at the evaluation size."""
    cloud = with_albedo(group.cloud, params.albedo)
    n = len(cloud)
    images = [render_rows(ctx, cloud, [], np.zeros((0, n, 3)),
                          dataclasses.replace(params, ambient=1.0), group.views)]
    if params.octave_light == "chords":
        values, through = octave_transmittances(cloud, params, group.light.direction, K_MAX,
                                                ctx)
    else:
        values = None
        through = through_transmittance(ctx, cloud, group.light, params)
    depth = depth_weights(through, params)
    for octave in range(K_MAX):
        transmittance = (values[octave] if values is not None else
                         light_pass(ctx, cloud, group.light, params, octave=octave).transmittance)
        rows = np.zeros((K_MAX, n, 3))
        rows[octave] = lit_colors(cloud, [group.light], transmittance[None], params)[0]
        if octave:
            rows[octave] *= depth[:, None]
        images.append(render_rows(ctx, cloud, [group.light], rows, params, group.views))
    return np.array([[downsample(i[..., :3], EVAL_DOWNSAMPLE) for i in row] for row in images])


def best_weights(basis: np.ndarray, refs: np.ndarray, b: float) -> dict:
    """The best (K, a ≤ b, ambient ≥ 0) for one basis: its error √(mean_v e_v²) and choice.

    basis: (K_MAX + 1, views, h, w, 3); refs: (views, h, w, 3), at the evaluation size.
    """
    energy = (refs ** 2).sum(axis=(1, 2, 3))
    unlit = basis[0]
    best, per_k = None, {}
    for k in range(1, K_MAX + 1):
        for a in [x for x in np.round(np.arange(0.05, 1.0001, 0.05), 2) if x <= b + 1e-9]:
            lit = sum((a ** i) * basis[1 + i] for i in range(k))
            residual = refs - lit
            num = ((residual * unlit).sum(axis=(1, 2, 3)) / energy).sum()
            den = ((unlit * unlit).sum(axis=(1, 2, 3)) / energy).sum()
            ambient = max(0.0, num / den) if den > 0 else 0.0
            e2 = ((lit + ambient * unlit - refs) ** 2).sum(axis=(1, 2, 3)) / energy
            error = float(np.sqrt(e2.mean()))
            if best is None or error < best["error"]:
                best = {"error": error, "octaves": k, "octave_contribution": float(a),
                        "ambient": float(ambient)}
            if error < per_k.get(k, (np.inf,))[0]:
                per_k[k] = (error, float(a), float(ambient))
    return {**best, "per_k": per_k}


def evaluate(ctx, groups: list[Group], constants: dict) -> dict:
    """best_weights over every fitting view for one light-pass setting."""
    params = octave_params(**constants)
    basis = np.concatenate([group_basis(ctx, g, params) for g in groups], axis=1)
    refs = np.array([downsample(v.image[..., :3].astype(np.float64), EVAL_DOWNSAMPLE)
                     for g in groups for v in g.views])
    return best_weights(basis, refs, constants["octave_extinction"])


def fit(ctx, groups: list[Group], fixed: dict, rounds: int = 2,
        log: Callable[[str], None] = print) -> tuple[dict, dict]:
    """(light-pass constants, best_weights) by coordinate descent from START over GRIDS, with
    `fixed` (medium_constants) held."""
    if any(g.split != "fitting" for g in groups):
        raise ValueError("the octave model is fitted on the fitting third only")
    constants = {**START, **fixed}
    current = evaluate(ctx, groups, constants)
    log(f"start {constants}: {current['error']:.4f}")
    for round_ in range(rounds):
        for name, grid in GRIDS.items():
            for value in grid:
                trial = {**constants, name: float(value)}
                if trial == constants:
                    continue
                result = evaluate(ctx, groups, trial)
                if result["error"] < current["error"]:
                    constants, current = trial, result
            log(f"round {round_ + 1} {name}: {constants} error {current['error']:.4f} "
                f"(K {current['octaves']}, a {current['octave_contribution']}, ambient "
                f"{current['ambient']:.4f})")
    return constants, current
