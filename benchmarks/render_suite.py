"""Render the committed radiance reference set (cloudbake/reference/suite.py) with Mitsuba 3.

    PYTHONPATH=. python benchmarks/render_suite.py [--out tests/references] [--spp N]
        [--noise CLOUD-SUN-VIEW]

writes one 48 px half-float RGBA EXR per view and index.json (every input and this command)
into --out. --noise renders one view again with another seed and prints the relative RMS
difference of the two, /√2: the noise of one render (recorded in the index as "noise").
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from cloudbake.reference.density import resolution_for
from cloudbake.reference.pathtrace import path_traced_image
from cloudbake.reference.suite import suite_cloud, suite_views, sun_light
from cloudbake.reference.suite_render import MAX_DEPTH, PHASE, G, read_suite, render_suite
from cloudbake.shading.model import ModelParams

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "tests" / "references"


def noise(out: Path, label: str) -> dict:
    """Render `label` again with another seed: the relative RMS of one render's noise."""
    index, images = read_suite(out)
    first = next(s for s in images if s.view.label == label)
    cloud = suite_cloud(first.view.cloud)
    started = time.perf_counter()
    again = path_traced_image(cloud, [sun_light(first.view.sun)], ModelParams(),
                              first.view.direction, first.view.up, index["size"],
                              first.record["spp"],
                              phase=PHASE, g=G, resolution=resolution_for(cloud),
                              max_depth=MAX_DEPTH, seed=1000 + first.record["seed"])
    a, b = first.image[..., :3].astype(np.float64), again[..., :3].astype(np.float64)
    relative = float(np.sqrt(((a - b) ** 2).sum() / (0.5 * (a * a + b * b)).sum()) / np.sqrt(2))
    return {"view": label, "rel_rms": round(relative, 4),
            "seconds": round(time.perf_counter() - started, 1)}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--spp", type=int, default=1024)
    parser.add_argument("--noise", action="append", default=[],
                        help="a view label to render twice (repeatable)")
    args = parser.parse_args(argv)
    command = "PYTHONPATH=. python benchmarks/render_suite.py " + shlex.join(sys.argv[1:])
    index = render_suite(args.out, args.spp, command)
    print(f"{len(index['views'])} views in {index['seconds']} s ({len(suite_views())} defined)")
    if args.noise:
        import json

        index["noise"] = [noise(args.out, label) for label in args.noise]
        for n in index["noise"]:
            print(f"noise {n['view']}: relative RMS {n['rel_rms']} ({n['seconds']} s)")
        (args.out / "index.json").write_text(json.dumps(index, indent=1) + "\n",
                                             encoding="utf-8")


if __name__ == "__main__":
    main()
