"""What the client knows of each asset's tries (their starts are events from the workers),
and the one-line cause of a failure made from them (README, "Faults")."""

from __future__ import annotations

from dataclasses import dataclass, field

from cloudbake.many.records import AssetRecord, Cause
from cloudbake.many.task import BakeJob, TryStart

#: The words of each cause that a try can end with, as the summary says it.
_WORDS = {Cause.WORKER_DIED: "worker died", Cause.OUT_OF_MEMORY: "out of memory (over the "
          "worker's memory limit)", Cause.CRASHED: "crashed"}


@dataclass
class Try:
    """One try of an asset: where it ran, when the client heard it start, how it ended."""

    number: int
    worker: str
    pid: int
    started: float  #: time.monotonic() on the client
    end: Cause | None = None  #: why it failed; None while it runs, or when it baked
    over: bool = False
    detail: str | None = None  #: a crash's one-line exception


@dataclass
class AssetRun:
    """One asset being baked: its job, its record so far, its Dask future and its tries."""

    job: BakeJob
    record: AssetRecord
    future: object = None
    submissions: int = 0
    tries: list[Try] = field(default_factory=list)

    def started(self, start: TryStart, now: float) -> None:
        """A new try started: one still open died with its worker (Dask re-ran the task)."""
        self.close(Cause.WORKER_DIED)
        self.tries.append(Try(start.number, start.worker, start.pid, now))

    def current(self) -> Try | None:
        return self.tries[-1] if self.tries and not self.tries[-1].over else None

    def close(self, end: Cause | None, detail: str | None = None) -> None:
        """The open try (if any) ended: failed with `end`, or baked (None)."""
        current = self.current()
        if current is not None:
            current.over, current.end, current.detail = True, end, detail

    def tries_left(self) -> bool:
        return len(self.tries) < self.job.tries and self.submissions < self.job.tries

    def failure(self, oom_pids: set[int], timeout_s: float | None) -> tuple[Cause, str]:
        """The cause of the asset's failure after its tries, and the line that says it."""
        ends = [Cause.OUT_OF_MEMORY if t.end is Cause.WORKER_DIED and t.pid in oom_pids
                else t.end for t in self.tries if t.end is not None]
        if not ends:  # Dask gave up on it while it waited on workers that died
            return Cause.WORKER_DIED, (f"worker died {self.submissions} times before the bake "
                                       "started")
        counts: dict[Cause, int] = {}
        for end in ends:
            counts[end] = counts.get(end, 0) + 1
        words = {**_WORDS, Cause.TIMED_OUT: f"timed out after {timeout_s or 0:g} s"}
        line = "; ".join(f"{words[c]} {n} time{'s' if n > 1 else ''}"
                         for c, n in counts.items())
        crash = next((t.detail for t in reversed(self.tries) if t.end is Cause.CRASHED), None)
        line += f": {crash}" if crash else ""
        return ends[-1], line
