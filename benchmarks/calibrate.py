"""Fit `--model calibrated` to the path-traced references (cloudbake/bench/calibrate.py).

    PYTHONPATH=. python -m benchmarks.calibrate [--cache DIR]

Prints the grid's best, the paper's constants for comparison, and the entry for
shading/model.py.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from cloudbake.bench.calibrate import evaluate, fit_ambient, harris_image, references
from cloudbake.gl.context import shared_context
from cloudbake.reference.cache import DEFAULT_CACHE, reference_set
from cloudbake.shading.model import ModelParams


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, default=DEFAULT_CACHE)
    args = parser.parse_args(argv)
    ctx = shared_context()
    cloud, lights, views = references(args.cache)
    refs = [r for _, r in views]
    dark = [dataclasses.replace(light, color=np.zeros(3)) for light in lights]
    best = None
    for g in np.round(np.arange(0.0, 0.91, 0.1), 2):
        for albedo in np.round(np.geomspace(0.005, 1.0, 12), 4):
            params = ModelParams(phase="henyey-greenstein", g=float(g), albedo=float(albedo),
                                 ambient=0.0)
            unlit = [harris_image(ctx, cloud, dark, dataclasses.replace(params, ambient=1.0),
                                  d, r.shape[0]) for d, r in views]
            lit = [harris_image(ctx, cloud, lights, params, d, r.shape[0]) for d, r in views]
            ambient, error = fit_ambient(unlit, lit, refs)
            if best is None or error < best[0]:
                best = (error, float(g), float(albedo), ambient)
    error, g, albedo, ambient = best
    fitted = ModelParams.named("calibrated", g=g, albedo=albedo, ambient=round(ambient, 3))
    paper = evaluate(ctx, cloud, lights, views, ModelParams())
    print(f"paper's model (harris defaults): error {paper:.3f}")
    print(f"calibrated: g = {g}, albedo = {albedo}, ambient = {ambient:.3f}: error "
          f"{evaluate(ctx, cloud, lights, views, fitted):.3f} (grid {error:.3f})")
    print(f"MODELS['calibrated'] = {{'phase': 'henyey-greenstein', 'g': {g}, "
          f"'albedo': {albedo}, 'ambient': {round(ambient, 3)}}}")
    for (direction, ref), label in zip(views, [v.label for v in reference_set()], strict=True):
        mine = harris_image(ctx, cloud, lights, fitted, direction, ref.shape[0])
        paper = harris_image(ctx, cloud, lights, ModelParams(), direction, ref.shape[0])
        print(f"  {label:<10} mean radiance: reference {ref[..., :3].mean():.4f}, harris "
              f"{paper[..., :3].mean():.4f}, calibrated {mine[..., :3].mean():.4f}")


if __name__ == "__main__":
    main()
