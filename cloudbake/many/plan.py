"""What bake-many does with each asset before its bake: the record it starts with and the
job to run, or why none is needed (up to date: skipped; unreadable: failed)."""

from __future__ import annotations

import stat
from collections.abc import Callable
from pathlib import Path

from cloudbake.digest import input_digest
from cloudbake.errors import CloudbakeError
from cloudbake.many.assets import Asset
from cloudbake.many.keys import bake_key, layered_options, output_key
from cloudbake.many.records import AssetRecord, Cause, Status
from cloudbake.many.task import BakeJob
from cloudbake.many.tasklog import append_line
from cloudbake.many.tries import AssetRun


def _input_key(asset: Asset, options) -> str:
    """The key of the asset's bake; a CloudbakeError when its input cannot be read."""
    try:
        mode = Path(asset.input).stat().st_mode
        if not stat.S_ISREG(mode):  # a pipe or device would block or never end
            raise CloudbakeError("not a regular file", file=asset.input)
        return bake_key(input_digest(asset.input), options.settings())
    except FileNotFoundError:
        raise CloudbakeError("input file not found", file=asset.input) from None
    except OSError as exc:
        raise CloudbakeError(f"cannot read the input ({exc.strerror})",
                             file=asset.input) from None


def prepare(asset: Asset, config: dict, overrides: dict, outroot: Path, force: bool,
            record_timings: bool, tries: int, topic: str) -> AssetRun | AssetRecord:
    """The asset's run (job and record), or its record when it is already final."""
    record = AssetRecord.of(asset)
    try:
        options = layered_options(config, overrides, asset.overrides)
        record = record.with_(key=_input_key(asset, options))
    except CloudbakeError as exc:
        return record.failed(Cause.BAD_INPUT, f"bad input: {exc}")
    out = outroot / asset.name
    if out.exists():
        existing = output_key(out)
        if existing is None and (not out.is_dir() or any(out.iterdir())):
            return record.failed(Cause.BAD_INPUT, "bad input: " + str(CloudbakeError(
                "exists and is not a cloudbake bake (no readable report.json); move it away",
                file=str(out))))
        if existing == record.key and not force:
            return record.with_(status=Status.SKIPPED)
    log = outroot / record.log
    log.unlink(missing_ok=True)  # the log tells this run's tries
    job = BakeJob(name=asset.name, input=asset.input, output=str(out), log=str(log),
                  options=options, topic=topic, record_timings=record_timings, tries=tries)
    return AssetRun(job=job, record=record)


def plan_assets(assets: list[Asset], config: dict, overrides: dict, outroot: Path,
                force: bool, record_timings: bool, tries: int, topic: str,
                on_record: Callable[[AssetRecord], None]
                ) -> tuple[dict[str, AssetRecord], list[AssetRun]]:
    """Every asset's record by name, and the runs to bake; the final ones (skipped, failed
    before any try) are reported to `on_record` now, a failure also in the asset's log."""
    records, runs = {}, []
    for asset in assets:
        planned = prepare(asset, config, overrides, outroot, force, record_timings, tries,
                          topic)
        if isinstance(planned, AssetRun):
            records[asset.name] = planned.record
            runs.append(planned)
            continue
        records[asset.name] = planned
        if planned.status is Status.FAILED:
            (outroot / planned.log).unlink(missing_ok=True)
            append_line(outroot / planned.log, f"ERROR {planned.error}")
        on_record(planned)
    return records, runs
