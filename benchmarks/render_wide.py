"""Render (or resume) the wide radiance reference set (cloudbake/reference/wide.py), Mitsuba 3.

    PYTHONPATH=. nice -n 19 python benchmarks/render_wide.py [--out tests/references_wide]
        [--limit N] [--threads 2]

Renders every view the index does not list yet, in the set's priority order (a little of
every cloud first), writing each one (two seeds, staged and renamed) and the index at once.
Stop it at any moment (SIGTERM, SIGINT): what is written is whole; run it again to go on, from
the last finished chunk of the view it was in (kept in --work, default .cache/).
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

from cloudbake.reference.wide import wide_views
from cloudbake.reference.wide_render import render_wide

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "tests" / "references_wide"
#: Where a view's finished chunks wait until the view is (the repository's ignored .cache/).
DEFAULT_WORK = Path(__file__).resolve().parents[1] / ".cache" / "references_wide_work"
COMMAND = "PYTHONPATH=. nice -n 19 python benchmarks/render_wide.py"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--limit", type=int, help="render at most this many views, then stop")
    parser.add_argument("--work", type=Path, default=DEFAULT_WORK,
                        help="where each view's finished chunks wait until the view is")
    parser.add_argument("--threads", type=int, default=2, help="Mitsuba's worker threads")
    args = parser.parse_args(argv)
    # Die at once on either signal, even inside a render (a Python handler would wait for it
    # to return): every file is staged and renamed, so only the view in progress is lost.
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, signal.SIG_DFL)
    import drjit

    drjit.set_thread_count(args.threads)
    started = time.perf_counter()
    index = render_wide(args.out, COMMAND, limit=args.limit,
                        log=lambda line: print(line, flush=True), work=args.work)
    print(f"{len(index['views'])} views finished, {len(index['dropped'])} dropped, of "
          f"{len(wide_views())} defined ({time.perf_counter() - started:.0f} s this run)")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
