"""Render and cache the path-traced radiance/alpha references (README, "Benchmarks").

    PYTHONPATH=. python benchmarks/render_references.py [--cache DIR] [--size N] [--spp N]

renders the standard set of cloudbake/reference/cache.py (a 300-particle cloud from four view
directions) with Mitsuba 3 (cloudbake.reference.pathtrace) and caches each image as a float
RGBA EXR, keyed by a hash of every input, in the checkout's `.cache/references/` (gitignored).
The accuracy sweep (cloudbake/bench/accuracy.py) reads it back with `cached_references`, which
never renders and says why when a reference is missing.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cloudbake.reference.cache import (
    DEFAULT_CACHE,
    cache_path,
    load_or_render,
    reference_inputs,
    reference_set,
    view_options,
)
from cloudbake.reference.density import resolution_for, voxelize
from cloudbake.reference.transmittance import alpha_image
from cloudbake.views.camera import frame_up


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, default=DEFAULT_CACHE)
    parser.add_argument("--size", type=int, default=None, help="override every view's size")
    parser.add_argument("--spp", type=int, default=None, help="override every view's spp")
    args = parser.parse_args(argv)

    cloud, lights, params = reference_inputs()
    resolution = resolution_for(cloud)
    start = time.perf_counter()
    grid = voxelize(cloud, params, resolution)
    print(f"voxelise {len(cloud)} particles at {grid.sigma_t.shape[::-1]} voxels: "
          f"{time.perf_counter() - start:.2f} s")
    print(f"{'view':<10} {'size':>5} {'spp':>5} {'seconds':>8} {'cached':>6} "
          f"{'alpha mean |Δ|':>14} {'alpha max |Δ|':>13}")
    total = 0.0
    for view in reference_set():
        size = args.size or view.size
        spp = args.spp or view.spp
        direction = np.asarray(view.direction) / np.linalg.norm(view.direction)
        up = frame_up(direction)
        options = view_options(view, resolution)
        cached = cache_path(cloud, lights, params, direction, up, size, spp,
                            cache_dir=args.cache, **options).exists()
        start = time.perf_counter()
        image = load_or_render(cloud, lights, params, direction, up, size, spp,
                               cache_dir=args.cache, **options)
        seconds = time.perf_counter() - start
        total += seconds
        # Film alpha against the kernel oracle, box-filtered 4×4 like the film's pixels.
        oracle = alpha_image(cloud, params, direction, up, 4 * size)
        oracle = oracle.reshape(size, 4, size, 4).mean(axis=(1, 3))
        delta = np.abs(image[..., 3] - oracle)
        print(f"{view.label:<10} {size:>5} {spp:>5} {seconds:>8.2f} {str(cached):>6} "
              f"{delta.mean():>14.4f} {delta.max():>13.4f}")
    print(f"total {total:.1f} s; cache {args.cache}")


if __name__ == "__main__":
    main()
