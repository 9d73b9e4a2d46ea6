"""Experiment (issue 23, part 3): does lateral spread of multiply scattered light help octaves?

    PYTHONPATH=. python benchmarks/octave_spread.py [--spreads 0 0.5 1 2 4]

A candidate from the literature: each octave's light gathers over a wider patch (diffusion
spreads light scattered many times sideways). Emulated here in numpy, not in the shader:
octave i ≥ 1's light I_k,i is replaced by its Gaussian-weighted mean over the particles,
Σ_j w_kj I_j,i / Σ_j w_kj, w_kj = exp(−|p_k − p_j|² / (2σ_i²)), σ_i = s·i·(median radius).
For each fold of tests/references_wide/crossval.json, the octave constants stay the fold's
fitted ones; s is chosen on the training folds (with K, a and the ambient, best_weights), and
the held-out relative RMS as baked and pattern (24 px; no FLIP) are measured from the basis.
Prints the means over folds for s = 0 (the model as fitted) and the chosen s.
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import numpy as np

from cloudbake.atlas.images import downsample
from cloudbake.bench.crossval import WIDE, cv_set
from cloudbake.bench.octaves_fit import K_MAX, best_weights, octave_params
from cloudbake.bench.radiance import EVAL_DOWNSAMPLE, render_rows, with_albedo
from cloudbake.gl.context import shared_context
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.light.through import through_transmittance
from cloudbake.shading.octaves import depth_weights


def spread(values: np.ndarray, positions: np.ndarray, sigma: float) -> np.ndarray:
    """(n,) values averaged over the particles with Gaussian weights of width sigma."""
    if sigma <= 0.0:
        return values
    out = np.empty_like(values)
    for start in range(0, len(values), 512):
        d2 = ((positions[start:start + 512, None, :] - positions[None, :, :]) ** 2).sum(-1)
        w = np.exp(-0.5 * d2 / (sigma * sigma))
        out[start:start + 512] = (w @ values) / w.sum(axis=1)
    return out


def basis(ctx, group, params, s: float) -> np.ndarray:
    """bench/octaves_fit.group_basis with octave i ≥ 1's light spread by σ_i = s·i·r_med."""
    cloud = with_albedo(group.cloud, params.albedo)
    n = len(cloud)
    images = [render_rows(ctx, cloud, [], np.zeros((0, n, 3)),
                          dataclasses.replace(params, ambient=1.0), group.views)]
    depth = depth_weights(through_transmittance(ctx, cloud, group.light, params), params)
    r_med = float(np.median(cloud.radii))
    for octave in range(K_MAX):
        light = light_pass(ctx, cloud, group.light, params, octave=octave).transmittance
        if octave:
            light = spread(light, cloud.positions, s * octave * r_med)
        rows = np.zeros((K_MAX, n, 3))
        rows[octave] = lit_colors(cloud, [group.light], light[None], params)[0]
        if octave:
            rows[octave] *= depth[:, None]
        images.append(render_rows(ctx, cloud, [group.light], rows, params, group.views))
    return np.array([[downsample(i[..., :3], EVAL_DOWNSAMPLE) for i in row] for row in images])


def image_of(b: np.ndarray, choice: dict) -> np.ndarray:
    k, a = choice["octaves"], choice["octave_contribution"]
    return choice["ambient"] * b[0] + sum(a ** i * b[1 + i] for i in range(k))


def errors(images: np.ndarray, refs: np.ndarray) -> tuple[float, float]:
    e = np.sqrt(((images - refs) ** 2).sum(axis=(1, 2, 3)) / (refs ** 2).sum(axis=(1, 2, 3)))
    c, r = images.reshape(len(images), -1), refs.reshape(len(refs), -1)
    cos2 = (c * r).sum(1) ** 2 / np.maximum((c * c).sum(1) * (r * r).sum(1), 1e-300)
    p = np.sqrt(np.maximum(0.0, 1.0 - cos2))
    return float(np.sqrt((e ** 2).mean())), float(np.sqrt((p ** 2).mean()))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spreads", type=float, nargs="+", default=[0.0, 0.5, 1.0, 2.0, 4.0])
    args = parser.parse_args(argv)
    saved = json.loads((WIDE / "crossval.json").read_text(encoding="utf-8"))
    cvset = cv_set(labels=saved["views"])
    ctx = shared_context()
    views = cvset.views
    folds = np.array([v.record["fold"] for v in views])
    refs = np.array([downsample(v.image[..., :3].astype(np.float64), EVAL_DOWNSAMPLE)
                     for v in views])
    table = {}
    for fold_key, entry in saved["fitted"]["octaves"].items():
        fold = int(fold_key)
        p = entry["params"]
        constants = {k: p[k] for k in ("octave_extinction", "octave_eccentricity",
                                       "octave_forward", "octave_depth", "g", "albedo")}
        params = octave_params(**constants)
        train, test = folds != fold, folds == fold
        results = []
        for s in args.spreads:
            b = np.concatenate([basis(ctx, g, params, s) for g in cvset.groups], axis=1)
            choice = best_weights(b[:, train], refs[train], constants["octave_extinction"])
            held = errors(image_of(b[:, test], choice), refs[test])
            results.append((choice["error"], s, held))
            print(f"fold {fold} s {s}: training {choice['error']:.4f} held-out rel {held[0]:.4f}"
                  f" pattern {held[1]:.4f}", flush=True)
        base = next(r for r in results if r[1] == 0.0)
        best = min(results)
        table[fold] = (base[2], best[1], best[2])
    for name, pick in (("s = 0", lambda t: t[0]), ("s chosen on training", lambda t: t[2])):
        rel = np.mean([pick(t)[0] for t in table.values()])
        pat = np.mean([pick(t)[1] for t in table.values()])
        print(f"{name}: held-out rel RMS {rel:.4f}, pattern {pat:.4f} (mean over folds)")
    print("chosen s per fold:", {f: t[1] for f, t in table.items()})


if __name__ == "__main__":
    main()
