"""What bake-many does with each asset before and after its bake: the record it starts with
and the job to run (or why none is needed), and the record once Dask reports the outcome."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from cloudbake.errors import CloudbakeError
from cloudbake.many.assets import Asset
from cloudbake.many.keys import bake_key, file_sha256, layered_options, output_key
from cloudbake.many.summary import failed, new_record
from cloudbake.many.task import BakeJob, died_every_try, read_attempts


def prepare(asset: Asset, config: dict, overrides: dict, outroot: Path, force: bool,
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


def finished(record: dict, outcome, job: BakeJob) -> dict:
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
    return failed(record, f"crashed on each of {len(tries)} tries: {one_line(outcome)}; "
                  f"see {record['log']}", **last)


def one_line(exc: BaseException, limit: int = 300) -> str:
    """An exception as one line: its type and every argument (a USD error puts the cause in
    its second), whitespace collapsed, cut at `limit` characters."""
    text = " ".join(" ".join(str(arg).split()) for arg in exc.args) or str(exc)
    text = f"{type(exc).__name__}: {text}"
    return text if len(text) <= limit else text[: limit - 1] + "…"


def plan_assets(assets: list[Asset], config: dict, overrides: dict, outroot: Path,
                force: bool, record_timings: bool, tries: int,
                on_record: Callable[[dict], None]) -> tuple[dict[str, dict], dict[str, BakeJob]]:
    """Every asset's record by name, and the jobs to run; the final ones (skipped, failed
    before any try) are reported to `on_record` now, a failure also in the asset's log."""
    records, todo = {}, {}
    for asset in assets:
        records[asset.name], job = prepare(asset, config, overrides, outroot, force,
                                           record_timings, tries)
        if job is not None:
            todo[asset.name] = job
            continue
        if records[asset.name]["status"] == "failed":
            (outroot / records[asset.name]["log"]).write_text(
                f"ERROR {records[asset.name]['error']}\n", encoding="utf-8")
        on_record(records[asset.name])
    return records, todo
