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

from cloudbake.bench.radiance import EVAL_DOWNSAMPLE
from cloudbake.reference.suite import suite_views
from cloudbake.reference.suite_render import noise_of, render_again, render_suite

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "tests" / "references"


def noise(out: Path, label: str) -> dict:
    """Render `label` again with another seed: the relative RMS of one render's noise."""
    started = time.perf_counter()
    item, again = render_again(out, label)
    return {"view": label, "rel_rms": round(noise_of(item.image, again), 4),
            "rel_rms_eval": round(noise_of(item.image, again, EVAL_DOWNSAMPLE), 4),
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
