"""bake-many benchmark: 8 generated assets baked by Dask with 1 and 2 workers, by 8 sequential
`cloudbake bake` processes and in this process, all in one run (README, "Benchmarks").

- speed-up: 8 sequential processes / 2 workers (target ≥ 1.3× on 2 cores);
- overhead per asset of going through Dask: (1 worker − in-process) / 8, the embedded
  cluster's start and close included (target ≤ 0.5 s), and without them (the start and close
  of a 1-worker cluster that runs one trivial task, timed on its own); and within the one
  1-worker run, its wall time less its bakes as the worker timed them, per asset;
- a rerun with nothing to do (target < 5 s for 8 assets);
- 2 workers with one worker process SIGKILLed mid-bake: the wall time and the tries it took.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cloudbake.bake import bake_stage
from cloudbake.config import resolve_options
from cloudbake.generate import generate_stage

ASSETS = 8
#: Each asset: a generated cumulus of this many particles, baked with these options.
PARTICLES, QUICK_PARTICLES = 20_000, 5_000
OPTIONS = {"frames": 8, "tile": 64}


def _assets(folder: Path, count: int, particles: int) -> list[str]:
    paths = []
    for seed in range(1, count + 1):
        path = folder / f"cloud{seed}.usda"
        generate_stage("cumulus", str(path), seed=seed, particles=particles)
        paths.append(str(path))
    return paths


def _cli_options(options: dict) -> list[str]:
    return [arg for key, value in options.items() for arg in (f"--{key}", str(value))]


def _timed(run) -> tuple[float, object]:
    started = time.perf_counter()
    result = run()
    return time.perf_counter() - started, result


def _processes(inputs: list[str], out: Path, options: dict) -> None:
    """One `cloudbake bake` process per asset, one after another (as a shell loop would)."""
    exe = Path(sys.executable).parent / "cloudbake"
    for path in inputs:
        subprocess.run([str(exe), "bake", path, "-o", str(out / Path(path).stem), "-q",
                        *_cli_options(options)], check=True)


def _in_process(inputs: list[str], out: Path, options: dict) -> None:
    resolved = resolve_options(None, {"bake": options})
    for path in inputs:
        bake_stage(path, str(out / Path(path).stem), resolved)


def _many(inputs: list[str], out: Path, workers: int, options: dict) -> dict:
    from cloudbake.many import bake_many

    summary = bake_many(inputs, out, overrides={"bake": options}, workers=workers)
    if summary["totals"]["failed"]:
        raise RuntimeError(f"bench: bake-many failed: {summary['assets']}")
    return summary


def _many_with_a_kill(inputs: list[str], out: Path, options: dict) -> tuple[dict, float]:
    """2 workers; the worker running the first bake is SIGKILLed as that bake starts.
    Returns the summary and how long after the start the kill came."""
    from cloudbake.many import bake_many

    started = time.perf_counter()
    killed: list[float] = []

    def kill_first(start) -> None:  # each try's start: (asset, number, worker, pid)
        if not killed and start.asset == Path(inputs[0]).stem:
            os.kill(start.pid, signal.SIGKILL)
            killed.append(time.perf_counter() - started)

    summary = bake_many(inputs, out, overrides={"bake": options}, workers=2, on_try=kill_first)
    return summary, killed[0] if killed else 0.0


def _cluster_start_and_close() -> None:
    from cloudbake.many.engine import Engine, Farm

    with Engine(Farm(workers=1), lambda _record: None).connected(allowed_failures=1) as engine:
        engine.client.submit(sum, [1, 2], pure=False).result()  # a worker is up, answering


def _best_times(inputs: list[str], root: Path, repeats: int, options: dict
                ) -> tuple[dict[str, float], dict[str, object]]:
    """The best wall seconds of each way to bake (the ways alternating in every repeat so
    that load from other processes falls on all of them alike), and each best run's result."""
    ways = {
        "processes": lambda out: _processes(inputs, out, options),
        "in_process": lambda out: _in_process(inputs, out, options),
        "start": lambda out: _cluster_start_and_close(),
        "one": lambda out: _many(inputs, out, 1, options),
        "two": lambda out: _many(inputs, out, 2, options),
    }
    best, results = {name: float("inf") for name in ways}, {}
    for repeat in range(repeats):
        for name, way in ways.items():
            out = root / f"{name}{repeat}"
            seconds, result = _timed(lambda way=way, out=out: way(out))
            if seconds < best[name]:
                best[name], results[name] = seconds, result
    return best, results


def bench_many(quick: bool = False, repeats: int | None = None, particles: int | None = None,
               options: dict | None = None, assets: int = ASSETS) -> dict:
    """Every figure of the module docstring, measured in one run (seconds and ratios; the
    best of `repeats`, default 1 with `quick` and 2 without). `particles` per asset and the
    bake `options` ({"frames": 8, "tile": 64}) default to the module's; `assets` is 8."""
    particles = particles or (QUICK_PARTICLES if quick else PARTICLES)
    repeats = repeats or (1 if quick else 2)
    options = options or OPTIONS
    with tempfile.TemporaryDirectory(prefix="cloudbake-bench-many-") as tmp:
        root = Path(tmp)
        inputs = _assets(root / "in", assets, particles)
        best, results = _best_times(inputs, root, repeats, options)
        processes, in_process, start = best["processes"], best["in_process"], best["start"]
        one, two = best["one"], best["two"]
        rerun, summary = _timed(lambda: _many(inputs, root / "two0", 2, options))
        killed, (kill_summary, killed_at) = _timed(
            lambda: _many_with_a_kill(inputs, root / "killed", options))
    skipped = summary["totals"]["skipped"]
    # the same 1-worker run's bakes as timed on the worker: what Dask adds, free of the drift
    # in load between separate runs
    worker_seconds = sum(r["seconds"] for r in results["one"]["assets"])
    victim = kill_summary["assets"][0]
    return {
        "assets": assets, "particles": particles, "repeats": repeats,
        "frames": options["frames"], "tile": options["tile"],
        "processes_s": processes, "in_process_s": in_process, "dask_1_worker_s": one,
        "dask_2_workers_s": two, "rerun_nothing_to_do_s": rerun, "rerun_skipped": skipped,
        "speedup_2_workers_vs_processes": processes / two,
        "speedup_1_worker_vs_processes": processes / one,
        "speedup_2_vs_1_worker": one / two,
        "overhead_per_asset_s": (one - in_process) / assets,
        "cluster_start_and_close_s": start,
        "overhead_per_asset_after_start_s": (one - in_process - start) / assets,
        "bakes_on_the_worker_s": worker_seconds,
        "overhead_per_asset_in_run_s": (one - worker_seconds) / assets,
        "killed_run_s": killed, "killed_after_s": killed_at,
        "killed_asset_attempts": victim["attempts"], "killed_asset_status": victim["status"],
        "killed_run_failed": kill_summary["totals"]["failed"],
        "killed_run_vs_2_workers": killed / two,
    }


def format_many_table(row: dict) -> str:
    return "\n".join([
        f"bake-many: {row['assets']} generated assets of {row['particles']} particles, "
        f"{row['frames']}×{row['frames']} frames of {row['tile']} px (one run; wall seconds, "
        f"best of {row['repeats']})",
        f"  {row['assets']} sequential `cloudbake bake` processes   {row['processes_s']:8.2f} s",
        f"  in this process, one after another        {row['in_process_s']:8.2f} s",
        f"  bake-many, 1 worker                       {row['dask_1_worker_s']:8.2f} s",
        f"  bake-many, 2 workers                      {row['dask_2_workers_s']:8.2f} s   "
        f"{row['speedup_2_workers_vs_processes']:.2f}× the processes (target ≥ 1.3×), "
        f"{row['speedup_2_vs_1_worker']:.2f}× 1 worker",
        f"  overhead per asset through Dask (1 worker − in process, cluster start included) "
        f"{row['overhead_per_asset_s']:.3f} s (target ≤ 0.5 s)",
        f"    the cluster's start and close alone {row['cluster_start_and_close_s']:.2f} s; "
        f"per asset without them {row['overhead_per_asset_after_start_s']:.3f} s",
        f"    within the 1-worker run: (wall − its bakes as timed on the worker "
        f"{row['bakes_on_the_worker_s']:.2f} s) / {row['assets']} = "
        f"{row['overhead_per_asset_in_run_s']:.3f} s per asset (cluster start included)",
        f"  rerun with nothing to do                  {row['rerun_nothing_to_do_s']:8.2f} s   "
        f"({row['rerun_skipped']} skipped; target < 5 s)",
        f"  2 workers, one SIGKILLed {row['killed_after_s']:.2f} s in     "
        f"{row['killed_run_s']:8.2f} s   ({row['killed_run_vs_2_workers']:.2f}× the run "
        f"without; the killed bake {row['killed_asset_status']} after "
        f"{row['killed_asset_attempts']} tries, {row['killed_run_failed']} failed)",
    ])
