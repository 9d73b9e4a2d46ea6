"""`cloudbake bake-many`: one bake per asset on Dask distributed (spec/scale.md).

A thin layer over `api.bake`: it knows Dask and nothing about GL. Each asset bakes into
OUTROOT/<name>/ exactly as `cloudbake bake` would; an output whose report carries the asset's
key is skipped; OUTROOT/summary.json and OUTROOT/logs/<name>.log say what happened.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

from cloudbake.config import load_config
from cloudbake.errors import CloudbakeError
from cloudbake.many.assets import Asset, collect_assets
from cloudbake.many.keys import bake_key, file_sha256, layered_options, output_key
from cloudbake.many.summary import (
    failed,
    format_summary,
    new_record,
    summary_document,
    write_summary,
)
from cloudbake.many.task import BakeJob, died_every_try, read_attempts

__all__ = ["bake_many", "format_summary", "MISSING_DASK"]

MISSING_DASK = ("bake-many needs Dask distributed: pip install 'cloudbake[many]' "
                "(or run: bash tools/setup.sh)")

#: Called with each asset's record as soon as its status is known.
OnRecord = Callable[[dict], None]


def _check_dask() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise CloudbakeError(MISSING_DASK) from None


def _prepare(asset: Asset, config: dict, overrides: dict, outroot: Path, force: bool,
             record_timings: bool, tries: int) -> tuple[dict, BakeJob | None]:
    """The asset's record, and the job to run unless it is already final (skipped, failed)."""
    record = new_record(asset)
    try:
        options = layered_options(config, overrides, asset.overrides)
        record["key"] = bake_key(file_sha256(asset.input), options.settings())
    except CloudbakeError as exc:
        return failed(record, str(exc)), None
    except FileNotFoundError:
        return failed(record, str(CloudbakeError("input file not found", file=asset.input))), None
    except OSError as exc:
        return failed(record, str(CloudbakeError(f"cannot read the input ({exc.strerror})",
                                                 file=asset.input))), None
    out = outroot / asset.name
    if out.exists():
        existing = output_key(out)
        if existing is None and (not out.is_dir() or any(out.iterdir())):
            return failed(record, str(CloudbakeError(
                "exists and is not a cloudbake bake (no readable report.json); move it away",
                file=str(out)))), None
        if existing == record["key"] and not force:
            return dict(record, status="skipped"), None
    log = outroot / record["log"]
    log.unlink(missing_ok=True)  # the log tells this run's tries
    return record, BakeJob(name=asset.name, input=asset.input, output=str(out), log=str(log),
                           options=options, record_timings=record_timings, tries=tries)


def _finished(record: dict, outcome, job: BakeJob) -> dict:
    """The record once the task is done: its result, its exception, or None (scheduler lost)."""
    from distributed import KilledWorker

    tries = read_attempts(job.log)
    last = {"attempts": len(tries), "worker": tries[-1] if tries else None}
    if isinstance(outcome, dict):
        return dict(record, **{k: outcome[k] for k in ("status", "error", "seconds", "worker",
                                                       "attempts")})
    if outcome is None and output_key(job.output) == record["key"]:
        return dict(record, **last, status="baked")  # it finished; its result was lost
    if outcome is None:
        return failed(record, "not finished: the Dask scheduler went away", **last)
    if isinstance(outcome, KilledWorker):
        return failed(record, died_every_try(len(tries), job.log), **last)
    return failed(record, f"crashed on each of {len(tries)} tries: {_one_line(outcome)}; "
                  f"see {record['log']}", **last)


def _one_line(exc: BaseException, limit: int = 300) -> str:
    """An exception as one line: its type and every argument (a USD error puts the cause in
    its second), whitespace collapsed, cut at `limit` characters."""
    text = " ".join(" ".join(str(arg).split()) for arg in exc.args) or str(exc)
    text = f"{type(exc).__name__}: {text}"
    return text if len(text) <= limit else text[: limit - 1] + "…"


def bake_many(inputs: list[str], outroot: str | Path, *, jobs: str | None = None,
              config_path: str | None = None, overrides: dict | None = None,
              workers: int | None = None, scheduler: str | None = None, retries: int = 2,
              force: bool = False, record_timings: bool = False,
              on_start: Callable[[int], None] | None = None,
              on_record: OnRecord | None = None) -> dict:
    """Bake every asset of `inputs` (files, folders) and `jobs` into OUTROOT/<name>/.

    Options: defaults ← `config_path` ← `overrides` (the command line) ← the asset's own
    (jobs file). Returns the summary, also written to OUTROOT/summary.json whatever happens;
    `error` in it says what stopped the run (e.g. the scheduler went away). `on_start` is
    called with the number of assets, then `on_record` with each record as soon as it is final.
    """
    from cloudbake.many.engine import SchedulerUnavailable, dask_client, run_jobs, worker_count

    _check_dask()
    started = time.perf_counter()
    on_record = on_record or (lambda _record: None)
    assets = collect_assets(list(inputs), jobs)
    config = load_config(config_path) if config_path else {}
    layered_options(config, overrides or {})  # a bad option fails the run once, here
    root = Path(outroot)
    if on_start:
        on_start(len(assets))
    (root / "logs").mkdir(parents=True, exist_ok=True)
    records, todo = {}, {}
    for asset in assets:
        records[asset.name], job = _prepare(asset, config, overrides or {}, root, force,
                                            record_timings, retries + 1)
        if job is None:
            if records[asset.name]["status"] == "failed":  # its log says why, as for the rest
                (root / records[asset.name]["log"]).write_text(
                    f"ERROR {records[asset.name]['error']}\n", encoding="utf-8")
            on_record(records[asset.name])
        else:
            todo[asset.name] = job
    engine = {"scheduler": scheduler or "local", "workers": 0, "retries": retries}
    error = None

    def collect(job: BakeJob, outcome) -> None:
        records[job.name] = _finished(records[job.name], outcome, job)
        on_record(records[job.name])

    try:
        if todo:
            count = workers or min(len(todo), os.cpu_count() or 1)
            # deaths Dask may blame on one task before failing it (see engine.py)
            allowed_failures = (retries + 1) * len(todo)
            with dask_client(scheduler, count, allowed_failures) as client:
                engine["scheduler"] = str(client.scheduler.address)
                engine["workers"] = worker_count(client)
                run_jobs(client, list(todo.values()), retries, collect)
    except SchedulerUnavailable as exc:
        error = f"{exc}; the summary lists what was done"
    finally:
        for name in todo:
            if records[name]["status"] is None:  # never reported: interrupted or unreachable
                records[name] = failed(records[name], error or "not finished: interrupted")
        summary = summary_document(list(records.values()), root, engine,
                                   time.perf_counter() - started, error)
        write_summary(root, summary)
    return summary
