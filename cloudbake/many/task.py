"""The one task bake-many puts on a Dask worker: bake one asset, as `cloudbake bake` would.

Bad input (CloudbakeError) is final: the task returns a failure record instead of raising,
so Dask's retries apply only to crashes (any other exception, or the worker process dying).
Each try appends to the asset's log, so the log holds the story of every attempt of the run.
The bake uses its worker process's one GL context (created on the first bake, kept for the
process's life); nothing here knows about GL.
"""

from __future__ import annotations

import contextlib
import logging
import os
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from cloudbake.config import BakeOptions
from cloudbake.errors import CloudbakeError

#: Each try's first line in the asset's log; counting them counts the tries of this run.
ATTEMPT_HEADER = "attempt "

log = logging.getLogger("cloudbake")


@dataclass(frozen=True)
class BakeJob:
    """Everything a worker needs to bake one asset (pickled to it)."""

    name: str
    input: str
    output: str
    log: str
    options: BakeOptions
    record_timings: bool = False
    tries: int = 3  #: the first try and --retries


def worker_address() -> str:
    """This worker's address, or 'local' when not run by a Dask worker."""
    from distributed import get_worker

    try:
        return str(get_worker().address)
    except ValueError:
        return "local"


def read_attempts(log_path: str | Path) -> list[str]:
    """The workers of each try recorded in an asset's log, in order."""
    try:
        lines = Path(log_path).read_text(encoding="utf-8").splitlines()
    except OSError:
        return []
    return [line.split(" on worker ", 1)[-1].split(" ", 1)[0]
            for line in lines if line.startswith(ATTEMPT_HEADER)]


def died_every_try(tries: int, log_path: str | Path) -> str:
    return (f"the worker process died during each of its {tries} tries (killed, out of "
            f"memory or crashed); see {Path(log_path).parent.name}/{Path(log_path).name}")


@contextlib.contextmanager
def _asset_log(path: Path, worker: str) -> Iterator[int]:
    """The cloudbake logger's INFO lines go to the asset's log for the block; yields the
    number of this try."""
    attempt = len(read_attempts(path)) + 1
    with path.open("a", encoding="utf-8") as stream:
        stream.write(f"{ATTEMPT_HEADER}{attempt} on worker {worker} (pid {os.getpid()})\n")
    handler = logging.FileHandler(path, mode="a", encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(levelname)s %(message)s"))
    level = log.level
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    try:
        yield attempt
    finally:
        log.setLevel(level)
        log.removeHandler(handler)
        handler.close()


def bake_asset(job: BakeJob) -> dict:
    """Bake `job.input` into `job.output` (replaced whole); a record of how it went.

    Raises whatever a crash raises (Dask then retries); returns status "failed" with the
    one-line error for bad input, and without trying again once `job.tries` tries have
    started and each died with its worker process.
    """
    from cloudbake.bake import bake_stage  # GL and USD: on the worker, when it first bakes

    worker = worker_address()
    started = time.perf_counter()
    earlier = read_attempts(job.log)
    if len(earlier) >= job.tries:  # every try so far died with its worker (see engine.py)
        return {"name": job.name, "worker": worker, "attempts": len(earlier), "seconds": 0.0,
                "status": "failed", "error": died_every_try(len(earlier), job.log)}
    with _asset_log(Path(job.log), worker) as attempt:
        record = {"name": job.name, "worker": worker, "attempts": attempt}
        try:
            report = bake_stage(job.input, job.output, job.options, overwrite=True,
                                record_timings=job.record_timings)
        except CloudbakeError as exc:
            log.error("failed (bad input, not retried): %s", exc)
            return dict(record, status="failed", error=str(exc),
                        seconds=time.perf_counter() - started)
        except Exception:
            log.exception("crashed; Dask retries it while retries are left")
            raise
        seconds = time.perf_counter() - started
        log.info("baked %d cloud(s) into %s in %.2f s", len(report["clouds"]), job.output,
                 seconds)
    return dict(record, status="baked", error=None, seconds=seconds)
