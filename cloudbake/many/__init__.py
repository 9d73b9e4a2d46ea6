"""`cloudbake bake-many`: one bake per asset on Dask distributed (README, "Baking many assets").

A thin layer over `api.bake`: it knows Dask and nothing about GL. Each asset bakes into
OUTROOT/<name>/ exactly as `cloudbake bake` would; an output whose report carries the asset's
key is skipped; OUTROOT/summary.json and OUTROOT/logs/<name>.log say what happened, also
when a fault or a signal (SIGINT, SIGTERM) ends the run.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from pathlib import Path

from cloudbake.config import load_config
from cloudbake.errors import CloudbakeError
from cloudbake.interrupt import Interrupted
from cloudbake.many.assets import collect_assets
from cloudbake.many.keys import layered_options, output_key
from cloudbake.many.plan import plan_assets
from cloudbake.many.records import AssetRecord, Cause, Status
from cloudbake.many.summary import format_summary, summary_document, write_summary
from cloudbake.output import remove_stale_staging

__all__ = ["bake_many", "format_summary", "MISSING_DASK", "DEFAULT_TIMEOUT_S",
           "DEFAULT_RECONNECT_S", "AssetRecord", "Cause", "Status"]

log = logging.getLogger("cloudbake")

MISSING_DASK = ("bake-many needs Dask distributed: pip install 'cloudbake[many]' "
                "(or run: bash tools/setup.sh)")
#: Seconds one try of one asset may run (a hero asset on llvmpipe takes minutes, not hours).
DEFAULT_TIMEOUT_S = 3600.0
#: Seconds to wait for a scheduler that went away to come back.
DEFAULT_RECONNECT_S = 60.0


def _check_dask() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise CloudbakeError(MISSING_DASK) from None


def _cores() -> int:
    """The cores this process may run on (a container's or a batch job's share)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _unfinished(run, cause: Cause, error: str | None) -> AssetRecord:
    """The record of an asset the run stopped before it was settled: baked if its output is
    whole (its try finished, its result was lost), else failed with what stopped the run."""
    if output_key(run.job.output) == run.record.key:
        return run.record.with_(status=Status.BAKED, attempts=len(run.tries))
    words = {Cause.INTERRUPTED: f"{error or 'interrupted'} before it finished",
             Cause.SCHEDULER_LOST: f"scheduler lost: {error}",
             Cause.NO_CLUSTER: f"not baked: {error}", Cause.CRASHED: f"not baked: {error}"}
    return run.record.failed(cause, words[cause], attempts=len(run.tries))


def bake_many(inputs: list[str], outroot: str | Path, *, jobs: str | None = None,
              config_path: str | None = None, overrides: dict | None = None,
              workers: int | None = None, scheduler: str | None = None, retries: int = 2,
              force: bool = False, record_timings: bool = False,
              timeout: float | None = DEFAULT_TIMEOUT_S, memory_limit: str | None = None,
              reconnect: float = DEFAULT_RECONNECT_S,
              on_start: Callable[[int], None] | None = None,
              on_record: Callable[[AssetRecord], None] | None = None,
              on_try: Callable | None = None) -> dict:
    """Bake every asset of `inputs` (files, folders) and `jobs` into OUTROOT/<name>/.

    Options: defaults ← `config_path` ← `overrides` (the command line) ← the asset's own
    (jobs file). `timeout` seconds per try (None: none), `memory_limit` per embedded worker
    (Dask's: "2GB"; None: auto), `reconnect` seconds to wait for a lost scheduler. Returns
    the summary, also written to OUTROOT/summary.json whatever happens (a signal too, which
    is then raised on as Interrupted); its `error` says what stopped the run. `on_start` is
    called with the number of assets, `on_record` with each AssetRecord once it is final,
    `on_try` with each try's TryStart (asset, number, worker, pid) as it starts.
    """
    from cloudbake.many.cluster import ClusterFailed
    from cloudbake.many.engine import Engine, Farm, SchedulerUnavailable

    _check_dask()
    started = time.perf_counter()
    report = on_record or (lambda _record: None)
    assets = collect_assets(list(inputs), jobs)
    config = load_config(config_path) if config_path else {}
    layered_options(config, overrides or {})  # a bad option fails the run once, here
    root = Path(outroot)
    if on_start:
        on_start(len(assets))
    (root / "logs").mkdir(parents=True, exist_ok=True)
    for asset in assets:  # a killed run's staging, also of assets this run skips as done
        remove_stale_staging(root / asset.name)
    farm = Farm(scheduler=scheduler, workers=workers or min(len(assets), _cores()),
                memory_limit=memory_limit, timeout_s=timeout or None, reconnect_s=reconnect)
    records: dict[str, AssetRecord] = {}

    def final(record: AssetRecord) -> None:
        records[record.name] = record
        report(record)

    engine = Engine(farm, final, on_try)
    planned, runs = plan_assets(assets, config, overrides or {}, root, force, record_timings,
                                retries + 1, engine.topic, report)
    records.update(planned)
    described = {"scheduler": scheduler or "local", "workers": 0, "retries": retries,
                 "timeout": farm.timeout_s}
    error, cause = None, Cause.INTERRUPTED
    try:
        if runs:
            # deaths Dask may blame on one task before failing it (see engine.py)
            with engine.connected(allowed_failures=(retries + 1) * len(runs)):
                described["scheduler"] = engine.address
                engine.run(runs)
    except SchedulerUnavailable as exc:
        error = str(exc)
        cause = Cause.SCHEDULER_LOST if engine.client is not None else Cause.NO_CLUSTER
    except ClusterFailed as exc:
        error, cause = str(exc), Cause.NO_CLUSTER
    except Interrupted as exc:
        error = f"interrupted by {exc}"
        raise
    except Exception as exc:  # Dask's or ours: still one line and a summary, never a traceback
        log.debug("bake-many stopped", exc_info=True)  # the traceback with -vv
        error, cause = f"bake-many stopped: {type(exc).__name__}: {exc}", Cause.CRASHED
        if isinstance(exc, CloudbakeError):
            raise
        raise CloudbakeError(error) from None
    finally:
        described["workers"] = engine.workers
        for run in runs:
            remove_stale_staging(Path(run.job.output))  # a killed bake's: its process is gone
            if records[run.job.name].status is None:
                records[run.job.name] = _unfinished(run, cause, error)
        summary = summary_document(list(records.values()), root, described,
                                   time.perf_counter() - started, error)
        write_summary(root, summary)
    return summary
