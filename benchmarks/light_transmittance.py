"""The octaves model with the light pass's transmittances against the same with the path
tracer's medium's own (bench/light_oracle.py: marched through its voxel grid, and summed by
chord shares as a light pass could), on every committed reference view, every other constant as
shipped; with --single, single scattering alone against a single-scattering path
trace of each wide view (Mitsuba, the `reference` extra; 128 spp, seconds a view).

    PYTHONPATH=. python benchmarks/light_transmittance.py [--single]
"""

from __future__ import annotations

import argparse

from cloudbake.bench.crossval import cv_set
from cloudbake.bench.light_oracle import compare, single_scattering, summary
from cloudbake.gl.context import shared_context
from cloudbake.shading.model import ModelParams


def _single_references(group, grid):
    from cloudbake.reference.pathtrace import path_traced_image
    from cloudbake.reference.suite_render import PHASE, G
    from cloudbake.reference.wide import SIZE

    return [path_traced_image(group.cloud, [group.light], ModelParams(), v.view.direction,
                              v.view.up, SIZE, 128, phase=PHASE, g=G, grid=grid, max_depth=2,
                              seed=7) for v in group.views]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--single", action="store_true",
                        help="single scattering against a single-scattering path trace")
    args = parser.parse_args()
    params = ModelParams.named("octaves")
    cvset = cv_set()
    if args.single:
        params = single_scattering(params)
        cvset = type(cvset)([g for g in cvset.groups if g.views[0].record["set"] == "wide"],
                            cvset.folds, cvset.notes)
    rows = compare(shared_context(), cvset, params,
                   _single_references if args.single else None)
    for key in ("view", "character"):
        table = summary(rows, key)
        print(f"\n| {key} | views | light pass: pattern, slope | voxel: pattern, slope | "
              "chords: pattern, slope |")
        print("|---|---|---|---|---|")
        for value in dict.fromkeys(r[key] for r in table):
            cells = {r["light"]: r for r in table if r[key] == value}
            print(f"| {value} | {cells['voxel']['views']} | " + " | ".join(
                f"{cells[light]['pattern']:.3f}, {cells[light]['contrast']:.2f}"
                for light in ("light pass", "voxel", "chords")) + " |")
    everything = summary([dict(r, all="all") for r in rows], "all")
    print("\nall: " + ", ".join(f"{r['light']} {r['pattern']:.3f}" for r in everything))


if __name__ == "__main__":
    main()
