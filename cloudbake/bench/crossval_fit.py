"""Fitting every model's constants on the training folds only (benchmarks/crossval.py).

Rendering is the cost, so each model setting is rendered once for every view of the set (a
Bank memoises the images at the evaluation size) and each fold then chooses on its training
views alone, in numpy:

- harris: the paper's constants, nothing fitted;
- calibrated (bench/calibrate.py's structure): a grid over the eye- and light-pass phase's HG
  g and the albedo a; the ambient in closed form per (g, a): the image is ambient·U + L
  (U the image with ambient 1 and no light, which depends on neither), so the ambient ≥ 0
  minimising Σ_v ‖C_v − R_v‖² / ‖R_v‖² is one weighted least-squares step;
- octaves (bench/octaves_fit.py): coordinate descent over its light-pass constants
  (b, c, f, β) from the shipped ones, K, a and the ambient chosen per setting
  (best_weights); octave 0's g and albedo are the medium's (medium_constants), not fitted.
  K is the fewest octaves within K_SLACK of the best training error (each costs a pass).

Every fold's objective is √(mean over its training views of e_v²), e_v the relative RMS as
baked (bench/radiance.py), every view weighing alike.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from cloudbake.atlas.images import downsample
from cloudbake.bench.crossval import CVSet
from cloudbake.bench.octaves_fit import best_weights, group_basis, octave_params
from cloudbake.bench.radiance import EVAL_DOWNSAMPLE, model_images, render_rows, with_albedo
from cloudbake.shading.model import MODELS, ModelParams

#: Fitting error the chosen K may give up against the best K (benchmarks/fit_octaves.py's).
K_SLACK = 0.005
CALIBRATED_G = (0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9)
CALIBRATED_ALBEDO = tuple(float(a) for a in np.round(np.geomspace(0.02, 0.5, 10), 4))
#: The octave descent's grids (a coarser copy of bench/octaves_fit.py's: a setting costs one
#: render of every view) and where it starts: the shipped constants.
OCTAVE_GRIDS = {
    "octave_extinction": (0.3, 0.4, 0.5, 0.6, 0.7),
    "octave_eccentricity": (0.4, 0.55, 0.65, 0.75, 0.9),
    "octave_forward": (0.4, 0.5, 0.55, 0.65, 0.8),
    "octave_depth": (0.25, 0.5, 1.0, 2.0),
}
OCTAVE_START = {k: MODELS["octaves"][k] for k in OCTAVE_GRIDS}


def _eval(image: np.ndarray) -> np.ndarray:
    return downsample(np.asarray(image, np.float64)[..., :3], EVAL_DOWNSAMPLE)


class Bank:
    """Every view's reference and model images at the evaluation size, rendered once."""

    def __init__(self, ctx, cvset: CVSet) -> None:
        self.ctx, self.set = ctx, cvset
        views = cvset.views
        self.labels = [v.view.label for v in views]
        self.folds = np.array([v.record["fold"] for v in views])
        self.refs = np.array([_eval(v.image) for v in views])
        self._memo: dict = {}

    def training(self, fold: int) -> np.ndarray:
        """Indices of the views outside `fold`."""
        return np.flatnonzero(self.folds != fold)

    def lit(self, params: ModelParams) -> np.ndarray:
        """(views, h, w, 3) the model's images with its ambient set to 0."""
        key = ("lit", params)
        if key not in self._memo:
            dark = dataclasses.replace(params, ambient=0.0)
            self._memo[key] = np.array([_eval(i) for g in self.set.groups
                                        for i in model_images(self.ctx, g, dark)[0]])
        return self._memo[key]

    def unlit(self, params: ModelParams) -> np.ndarray:
        """(views, h, w, 3) U: ambient 1, no light (the same for every phase and albedo)."""
        key = ("unlit", params.model)
        if key not in self._memo:
            rows = []
            for g in self.set.groups:
                cloud = with_albedo(g.cloud, params.albedo)
                rows += render_rows(self.ctx, cloud, [], np.zeros((0, len(cloud), 3)),
                                    dataclasses.replace(params, ambient=1.0), g.views)
            self._memo[key] = np.array([_eval(i) for i in rows])
        return self._memo[key]

    def octave_basis(self, constants: dict) -> np.ndarray:
        """(K_MAX + 1, views, h, w, 3) bench/octaves_fit.py's basis for these constants."""
        key = ("octaves", tuple(sorted(constants.items())))
        if key not in self._memo:
            params = octave_params(**constants)
            self._memo[key] = np.concatenate([group_basis(self.ctx, g, params)
                                              for g in self.set.groups], axis=1)
        return self._memo[key]


def _ambient_fit(lit: np.ndarray, unlit: np.ndarray, refs: np.ndarray) -> tuple[float, float]:
    """(ambient ≥ 0, √(mean_v e_v²)) for images ambient·U + L against R, views alike."""
    energy = (refs ** 2).sum(axis=(1, 2, 3))
    num = (((refs - lit) * unlit).sum(axis=(1, 2, 3)) / energy).sum()
    den = ((unlit * unlit).sum(axis=(1, 2, 3)) / energy).sum()
    ambient = max(0.0, num / den) if den > 0 else 0.0
    e2 = ((lit + ambient * unlit - refs) ** 2).sum(axis=(1, 2, 3)) / energy
    return float(ambient), float(np.sqrt(e2.mean()))


def fit_calibrated(bank: Bank, folds: list[int], log: Callable[[str], None] = print
                   ) -> dict[int, dict]:
    """{fold: {"params": MODELS-style entry, "training_error"}} over the (g, a) grid."""
    base = ModelParams.named("calibrated")
    unlit = bank.unlit(base)
    best: dict[int, tuple] = {}
    for g in CALIBRATED_G:
        for albedo in CALIBRATED_ALBEDO:
            lit = bank.lit(dataclasses.replace(base, g=g, albedo=albedo))
            for fold in folds:
                idx = bank.training(fold)
                ambient, error = _ambient_fit(lit[idx], unlit[idx], bank.refs[idx])
                if fold not in best or error < best[fold][0]:
                    best[fold] = (error, g, albedo, ambient)
        log(f"calibrated g {g}: " + ", ".join(f"fold {f} {best[f][0]:.4f}" for f in folds))
    return {f: {"params": {"phase": "henyey-greenstein", "g": g, "albedo": a,
                           "ambient": round(amb, 4)}, "training_error": round(e, 4)}
            for f, (e, g, a, amb) in best.items()}


def _octave_choice(bank: Bank, constants: dict, idx: np.ndarray) -> dict:
    basis = bank.octave_basis(constants)[:, idx]
    result = best_weights(basis, bank.refs[idx], constants["octave_extinction"])
    k = min(k for k, (e, _, _) in result["per_k"].items() if e <= result["error"] + K_SLACK)
    error, a, ambient = result["per_k"][k]
    return {"error": error, "best": result["error"], "octaves": k, "octave_contribution": a,
            "ambient": ambient}


def fit_octaves(bank: Bank, folds: list[int], fixed: dict, rounds: int = 1,
                log: Callable[[str], None] = print) -> dict[int, dict]:
    """{fold: {"params": MODELS-style entry, "training_error"}} by coordinate descent."""
    out = {}
    for fold in folds:
        idx = bank.training(fold)
        constants = {**OCTAVE_START, **fixed}
        current = _octave_choice(bank, constants, idx)
        for _ in range(rounds):
            for name, grid in OCTAVE_GRIDS.items():
                for value in grid:
                    trial = {**constants, name: float(value)}
                    if trial != constants:
                        result = _octave_choice(bank, trial, idx)
                        if result["best"] < current["best"]:
                            constants, current = trial, result
        log(f"octaves fold {fold}: {constants} K {current['octaves']} training error "
            f"{current['error']:.4f}")
        entry = {"phase": "henyey-greenstein", **constants,
                 "ambient": round(current["ambient"], 4), "octaves": current["octaves"],
                 "octave_contribution": current["octave_contribution"]}
        out[fold] = {"params": entry, "training_error": round(current["error"], 4)}
    return out

