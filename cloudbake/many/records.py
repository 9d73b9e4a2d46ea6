"""The typed records of a bake-many run: each asset's status, the cause of a failure, the
record that goes into OUTROOT/summary.json (schemas/summary.schema.json)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from enum import StrEnum

from cloudbake.many.assets import Asset


class Status(StrEnum):
    """Where an asset ended: baked this run, skipped as up to date, or failed."""

    BAKED = "baked"
    SKIPPED = "skipped"
    FAILED = "failed"


class Cause(StrEnum):
    """Why an asset failed (README, "Faults"): one per fault a farm brings."""

    BAD_INPUT = "bad-input"  #: CloudbakeError: final on the first try
    WORKER_DIED = "worker-died"  #: its worker process died (killed, or crashed in native code)
    OUT_OF_MEMORY = "out-of-memory"  #: Dask's nanny stopped the worker over its memory limit
    TIMED_OUT = "timed-out"  #: a try ran past --timeout; its worker was restarted
    CRASHED = "crashed"  #: an exception that is not bad input (a GL failure, a bug)
    DISK_FULL = "disk-full"  #: ENOSPC/EDQUOT while writing: final, nothing half-written
    SCHEDULER_LOST = "scheduler-lost"  #: the scheduler went away and did not come back
    NO_CLUSTER = "no-cluster"  #: the scheduler could not be reached, or the cluster not start
    INTERRUPTED = "interrupted"  #: SIGINT or SIGTERM stopped the run before it finished


@dataclass(frozen=True)
class AssetRecord:
    """One asset's line in the summary (paths relative to OUTROOT)."""

    name: str
    input: str
    output: str
    log: str
    key: str | None = None
    status: Status | None = None  #: None until the asset's outcome is known
    cause: Cause | None = None
    attempts: int = 0
    seconds: float = 0.0
    worker: str | None = None
    error: str | None = None

    @classmethod
    def of(cls, asset: Asset) -> AssetRecord:
        return cls(name=asset.name, input=asset.input, output=asset.name,
                   log=f"logs/{asset.name}.log")

    def failed(self, cause: Cause, error: str, **fields) -> AssetRecord:
        """This record as failed with `cause` and a one-line error."""
        line = " ".join(error.split()) or cause.value
        return replace(self, **fields, status=Status.FAILED, cause=cause, error=line)

    def with_(self, **fields) -> AssetRecord:
        return replace(self, **fields)

    def document(self) -> dict:
        """The record as summary.json holds it."""
        row = asdict(self)
        row["status"] = self.status.value if self.status else None
        row["cause"] = self.cause.value if self.cause else None
        row["seconds"] = round(float(self.seconds), 4)
        return row
