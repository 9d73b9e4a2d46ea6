"""Cross-validate every model by cloud on both committed reference sets (bench/crossval*.py).

    PYTHONPATH=. python benchmarks/crossval.py [--out tests/references_wide/crossval.json]
        [--rounds 1] [--readme README.md]

Uses every finished view of tests/references_wide and the views of tests/references (a cloud
that no longer builds as rendered is left out, and said so); fits calibrated and octaves on
the training folds of each fold only; renders each held-out view with its own fold's
constants; prints the means over folds of the three measures (the README's table), the
breakdown by view type, cloud character and sun band, and writes it all to --out.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

from cloudbake.bench.crossval import WIDE, cv_set, held_out_rows
from cloudbake.bench.crossval_fit import Bank, fit_calibrated, fit_octaves
from cloudbake.bench.crossval_report import (
    CHORDS,
    breakdowns,
    figures_table,
    fill_readme,
    record,
)
from cloudbake.bench.octaves_fit import medium_constants
from cloudbake.bench.radiance import SUITE
from cloudbake.gl.context import shared_context
from cloudbake.reference.suite_render import read_suite
from cloudbake.reference.wide import FOLDS
from cloudbake.shading.model import MODELS


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=WIDE / "crossval.json")
    parser.add_argument("--rounds", type=int, default=1, help="octave descent rounds")
    parser.add_argument("--readme", type=Path, help="fill this README's tables (markers)")
    args = parser.parse_args(argv)
    command = "PYTHONPATH=. python benchmarks/crossval.py " + shlex.join(sys.argv[1:])
    ctx = shared_context()
    cvset = cv_set()
    for note in cvset.notes:
        print(f"note: {note}")
    folds = sorted(set(cvset.folds.values()))
    print(f"{len(cvset.views)} views of {len(cvset.folds)} clouds in {len(folds)} folds "
          f"(of {FOLDS})", flush=True)
    bank = Bank(ctx, cvset)
    log = lambda line: print(line, flush=True)  # noqa: E731
    calibrated = fit_calibrated(bank, folds, log)
    octaves = fit_octaves(bank, folds, medium_constants(read_suite(SUITE)[0]), args.rounds,
                          log)
    # The same model lit by chords (shading/light/chords.py), its constants fitted afresh.
    chords = fit_octaves(bank, folds, {**medium_constants(read_suite(SUITE)[0]),
                                       "octave_light": "chords"}, args.rounds, log)
    fitted = {
        "harris": {f: {"model": "harris", "params": {}} for f in folds},
        "calibrated": {f: {"model": "calibrated", **calibrated[f]} for f in folds},
        "octaves": {f: {"model": "octaves", **octaves[f]} for f in folds},
        CHORDS: {f: {"model": "octaves", **chords[f]} for f in folds},
        # Shipped constants, for comparison only: they were fitted on some of these clouds.
        "calibrated (shipped, not cross-validated)": {
            f: {"model": "calibrated", "params": MODELS["calibrated"]} for f in folds},
        "octaves (shipped, not cross-validated)": {
            f: {"model": "octaves", "params": MODELS["octaves"]} for f in folds},
    }
    rows = held_out_rows(ctx, cvset, fitted)
    saved = record(command, cvset.notes, [v.view.label for v in cvset.views], cvset.folds,
                   fitted, rows)
    print(figures_table(saved["figures"]))
    print(breakdowns(saved, tuple(saved["fitted"])))
    args.out.write_text(json.dumps(saved, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    if args.readme:
        args.readme.write_text(fill_readme(args.readme.read_text("utf-8"), saved), "utf-8")
        print(f"filled the tables of {args.readme}")


if __name__ == "__main__":
    main()
