"""The one task bake-many puts on a Dask worker: bake one asset, as `cloudbake bake` would.

Every try first tells the scheduler it starts (an event on the run's topic, acknowledged
before the bake begins), so the tries of an asset are counted as data, also those whose
worker died: a try that finds `tries` starts already recorded does not bake again (Dask
re-runs a task whose worker died). Bad input and a full disk are final; any other exception
is returned as a crash for the client to retry. The bake uses its worker process's one GL
context (made by the first bake, kept for the process's life); nothing here knows about GL.
"""

from __future__ import annotations

import errno
import logging
import os
import time
from dataclasses import dataclass

from cloudbake.config import BakeOptions
from cloudbake.errors import CloudbakeError
from cloudbake.many.records import Cause, Status
from cloudbake.many.tasklog import asset_log

log = logging.getLogger("cloudbake")

#: The OSError numbers of a full disk (or a full quota): a retry would fail the same way.
DISK_FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT})


@dataclass(frozen=True)
class BakeJob:
    """Everything a worker needs to bake one asset (pickled to it)."""

    name: str
    input: str
    output: str
    log: str
    options: BakeOptions
    topic: str  #: the run's event topic on the scheduler (tries start there)
    record_timings: bool = False
    tries: int = 3  #: the first try and --retries


@dataclass(frozen=True)
class TryStart:
    """The event a try sends as it starts (msgpack-able as its dict)."""

    asset: str
    number: int
    worker: str
    pid: int


@dataclass(frozen=True)
class TryOutcome:
    """How one try ended, as the task returns it; `number` 0: no try was left to start."""

    number: int
    worker: str
    status: Status
    cause: Cause | None = None
    error: str | None = None
    seconds: float = 0.0

    def event(self) -> dict:
        """As plain values (an event is msgpack)."""
        return {"number": self.number, "worker": self.worker, "status": self.status.value,
                "cause": self.cause.value if self.cause else None, "error": self.error,
                "seconds": self.seconds}

    @classmethod
    def of_event(cls, event: dict) -> TryOutcome:
        cause = event["cause"]
        return cls(**dict(event, status=Status(event["status"]),
                          cause=Cause(cause) if cause else None))


def _worker():
    from distributed import get_worker

    try:
        return get_worker()
    except ValueError:
        return None


def _start_try(job: BakeJob, worker) -> TryStart | None:
    """This try's start, recorded on the scheduler; None when `job.tries` have started."""
    address = str(worker.address) if worker else "local"
    if worker is None:
        return TryStart(job.name, 1, address, os.getpid())
    from distributed import get_client

    client = get_client()
    earlier = sum(1 for _, event in client.get_events(job.topic)
                  if event.get("asset") == job.name and "outcome" not in event)
    if earlier >= job.tries:
        return None
    start = TryStart(job.name, earlier + 1, address, os.getpid())
    client.log_event(job.topic, vars(start))  # acknowledged: counted even if we die now
    return start


def _report(job: BakeJob, worker, outcome: TryOutcome) -> TryOutcome:
    """The outcome, also sent to the client as an event (acknowledged) before the task
    returns: the client never has to fetch a result from a worker that may be gone."""
    if worker is not None:
        from distributed import get_client

        get_client().log_event(job.topic, {"asset": job.name, "outcome": outcome.event()})
    return outcome


def disk_full(exc: BaseException) -> bool:
    """Whether `exc`, or an error it was raised from or during, is a full disk; by its errno,
    or by the system's words for it where a library gives only text (USD's Tf errors)."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, OSError) and exc.errno in DISK_FULL_ERRNOS:
            return True
        if any(os.strerror(number) in str(exc) for number in DISK_FULL_ERRNOS):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


def _one_line(exc: BaseException, limit: int = 300) -> str:
    """An exception as one line: its type and every argument (a USD error puts the cause in
    its second), whitespace collapsed, cut at `limit` characters."""
    text = " ".join(" ".join(str(arg).split()) for arg in exc.args) or str(exc)
    text = f"{type(exc).__name__}: {text}"
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _failure(exc: Exception) -> tuple[Cause, str]:
    if disk_full(exc):
        return Cause.DISK_FULL, f"disk full: {_one_line(exc)}"
    if isinstance(exc, CloudbakeError):
        return Cause.BAD_INPUT, f"bad input: {exc}"
    return Cause.CRASHED, _one_line(exc)


def bake_asset(job: BakeJob) -> TryOutcome:
    """Bake `job.input` into `job.output` (replaced whole, staged: never half-written)."""
    from cloudbake.bake import bake_stage  # GL and USD: on the worker, when it first bakes

    worker = _worker()
    start = _start_try(job, worker)
    if start is None:
        return _report(job, worker, TryOutcome(0, str(worker.address), Status.FAILED))
    started = time.perf_counter()
    header = f"attempt {start.number} on worker {start.worker} (pid {start.pid})"
    with asset_log(job.log, header, on_worker=worker is not None):
        try:
            report = bake_stage(job.input, job.output, job.options, overwrite=True,
                                record_timings=job.record_timings)
        except Exception as exc:
            cause, error = _failure(exc)
            if cause is Cause.CRASHED:
                log.exception("crashed; bake-many tries it again while tries are left")
            else:
                log.error("%s (final: not tried again)", error)
            return _report(job, worker, TryOutcome(
                start.number, start.worker, Status.FAILED, cause, error,
                time.perf_counter() - started))
        seconds = time.perf_counter() - started
        log.info("baked %d cloud(s) into %s in %.2f s", len(report["clouds"]), job.output,
                 seconds)
    return _report(job, worker, TryOutcome(start.number, start.worker, Status.BAKED,
                                           seconds=seconds))
