"""Estimate the committed references' Monte Carlo noise: views rendered again with another seed.

    PYTHONPATH=. python benchmarks/reference_noise.py LABEL [LABEL ...]

For each view label of tests/references, renders it once more at its own spp with seed
1000 + its seed, and prints the relative RMS of one render's noise at the committed size and at
the evaluation size of cloudbake/bench/radiance.py (2× box), and the HDR-FLIP between the two
renders (about what a perfect model would score).
"""

from __future__ import annotations

import argparse

from cloudbake.bench.radiance import EVAL_DOWNSAMPLE, SUITE, hdr_flip
from cloudbake.reference.suite_render import noise_of, render_again


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("labels", nargs="+")
    args = parser.parse_args(argv)
    print(f"{'view':<30} {'spp':>5} {'noise 48px':>10} {'noise 24px':>10} {'FLIP A|B':>9}")
    for label in args.labels:
        item, again = render_again(SUITE, label)
        print(f"{label:<30} {item.record['spp']:>5} {noise_of(item.image, again):>10.3f} "
              f"{noise_of(item.image, again, EVAL_DOWNSAMPLE):>10.3f} "
              f"{hdr_flip(again, item.image):>9.3f}", flush=True)


if __name__ == "__main__":
    main()
