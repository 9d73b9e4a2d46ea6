"""Every model's radiance error on the committed path-traced references, both thirds.

    PYTHONPATH=. python benchmarks/radiance_table.py [--out DIR] [--picture PNG]

Prints the README's table (relative RMS and mean HDR-FLIP per model and third, light-pass
seconds); with --out writes radiance_views.csv (one row per model and view) and
radiance.csv (the table); with --picture draws path tracer | harris | octaves for two
held-out views (docs/images/radiance_held_out.png in the README).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from cloudbake.bench.radiance_report import judged_models, markdown_table, measure, side_by_side
from cloudbake.gl.context import shared_context
from cloudbake.shading.model import ModelParams

PICTURE_VIEWS = ["field_member-sun35-front", "wisp-sun65-side"]


def _write(path: Path, rows: list[dict]) -> None:
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path)
    parser.add_argument("--picture", type=Path)
    parser.add_argument("--views", nargs="*", default=PICTURE_VIEWS)
    args = parser.parse_args(argv)
    ctx = shared_context()
    rows, summary = measure(ctx, judged_models())
    print(markdown_table(summary))
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        _write(args.out / "radiance_views.csv", rows)
        _write(args.out / "radiance.csv", summary)
        print(f"wrote {args.out}/radiance_views.csv, radiance.csv")
    if args.picture:
        models = [("harris", ModelParams.named("harris")),
                  ("octaves", ModelParams.named("octaves"))]
        print(f"wrote {side_by_side(ctx, args.views, models, args.picture)}")


if __name__ == "__main__":
    main()
