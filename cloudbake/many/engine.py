"""Dask distributed runs the bakes; this loop watches them (README, "Faults").

- One task per asset (task.py); each try's start is an event the client hears, so it knows
  which try runs where and since when.
- A try that runs past `timeout_s` is cancelled and its worker restarted (its nanny makes a
  new process); a crash or a death is tried again while the asset has tries left. Dask itself
  re-runs a task whose worker died; the task counts its own starts (task.py).
- Dask blames a worker's death on every task assigned to it, also those only waiting there,
  and fails one blamed more than `distributed.scheduler.allowed-failures` times
  (KilledWorker): that is submitted again while the asset has tries left.
- The scheduler going away: the client waits up to `reconnect_s` for it to come back, then
  submits again what was not finished (an output whose key is already there is done).
"""

from __future__ import annotations

import contextlib
import queue
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from cloudbake.many.cluster import EmbeddedCluster
from cloudbake.many.keys import output_key
from cloudbake.many.records import AssetRecord, Cause, Status
from cloudbake.many.task import TryOutcome, TryStart, bake_asset
from cloudbake.many.tries import AssetRun
from cloudbake.many.worker_setup import quiet_dead_clients

#: Seconds to reach a scheduler at first.
CONNECT_TIMEOUT_S = 10
#: How often the loop looks at the futures, the events and the clock.
POLL_S = 0.05
#: The worker resource a bake asks for where the cluster declares it (one bake per GPU).
RENDER_RESOURCE = "render"
#: The event topic of Dask's nanny when it stops a worker over its memory limit.
MEMORY_TOPIC = "worker-restart-memory"

#: Called with each asset's record once it is final; with each try as it starts.
OnRecord = Callable[[AssetRecord], None]
OnTry = Callable[[TryStart], None]


class SchedulerUnavailable(Exception):
    """The scheduler could not be reached, or went away and did not come back in time."""


@dataclass(frozen=True)
class Farm:
    """Where and how the bakes run (bake_many's options)."""

    scheduler: str | None = None  #: None: an embedded cluster
    workers: int = 1  #: of the embedded cluster
    memory_limit: str | None = None  #: per embedded worker, Dask's own ("2GB"); None: auto
    timeout_s: float | None = None  #: per try; None: none
    reconnect_s: float = 60.0  #: to wait for a scheduler that went away


def _connect(address: str, timeout: float):
    from distributed import Client

    quiet_dead_clients()
    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise SchedulerUnavailable(f"cannot reach the Dask scheduler at {address} "
                                   f"({exc})") from None


@contextlib.contextmanager
def _embedded(farm: Farm, allowed_failures: int) -> Iterator[EmbeddedCluster]:
    import dask
    import distributed  # noqa: F401  (its config first: leaving the set would drop it)

    with dask.config.set({"distributed.scheduler.allowed-failures": allowed_failures}):
        cluster = EmbeddedCluster(farm.workers, {RENDER_RESOURCE: 1}, farm.memory_limit)
    try:
        yield cluster
    finally:
        cluster.close()


class Engine:
    """One run's submissions, and the loop that settles each asset (see the module)."""

    def __init__(self, farm: Farm, on_record: OnRecord, on_try: OnTry | None = None):
        self.farm = farm
        self.on_record = on_record
        self.on_try = on_try or (lambda _start: None)
        self.topic = f"cloudbake-{uuid.uuid4().hex[:8]}"  # one per run: a scheduler sees many
        self.client = None
        self.cluster: EmbeddedCluster | None = None
        self.workers = 0
        self.runs: dict[str, AssetRun] = {}
        self._events: queue.Queue = queue.Queue()
        self._oom_pids: set[int] = set()
        self.resources: dict | None = None  #: what each bake asks of its worker

    @contextlib.contextmanager
    def connected(self, allowed_failures: int) -> Iterator[Engine]:
        """A client on the farm's scheduler, or on an embedded cluster that this closes."""
        with contextlib.ExitStack() as stack:
            if self.farm.scheduler:
                address = self.farm.scheduler
            else:
                self.cluster = stack.enter_context(_embedded(self.farm, allowed_failures))
                address = self.cluster.address
            self._attach(_connect(address, CONNECT_TIMEOUT_S))
            stack.callback(self._detach)
            yield self

    @property
    def address(self) -> str:
        return str(self.client.scheduler.address)

    def _attach(self, client) -> None:
        self.client = client
        client.subscribe_topic(self.topic, lambda event: self._events.put(event[1]))
        client.subscribe_topic(MEMORY_TOPIC, lambda event: self._events.put(event[1]))

    def _detach(self) -> None:
        try:
            self.client.close(timeout=2)
        except Exception:  # a timeout under load, a scheduler gone: nothing more to do
            pass
        finally:
            # A close cut short (by an exception, or a signal's Interrupted) leaves the client
            # "closing": its __del__ would close it again on an IOLoop gone by then, and print
            # that traceback as the process ends. What is left of it goes with the process.
            self.client.status = "closed"

    def _resources(self) -> dict | None:
        """{render: 1} if any worker declares it (then only those run bakes), else None."""
        if self.cluster is not None:
            return {RENDER_RESOURCE: 1}
        workers = self.client.scheduler_info().get("workers", {})
        self.workers = len(workers)
        declared = any(RENDER_RESOURCE in (w.get("resources") or {}) for w in workers.values())
        return {RENDER_RESOURCE: 1} if declared else None

    def _submit(self, run: AssetRun) -> None:
        run.submissions += 1
        run.future = self.client.submit(
            bake_asset, run.job, key=f"cloudbake-bake-{run.job.name}-{self.topic}-"
            f"{run.submissions}", pure=False, resources=self.resources)

    def run(self, runs: list[AssetRun]) -> None:
        """Bake every run's job; each asset's final record goes to `on_record`. Raises
        SchedulerUnavailable (the scheduler did not come back) or ClusterFailed (no worker
        could start); what was not settled then is the caller's to record."""
        self.runs = {run.job.name: run for run in runs}
        self.resources = self._resources()
        for run in runs:
            self._submit(run)
        while self.runs:
            self._take_events()
            for run in [r for r in self.runs.values() if r.future.status == "error"]:
                self._settle_error(run)
            self._check_timeouts()
            if self.cluster is not None:
                self.cluster.supervise()
                self.workers = max(self.workers, self.cluster.running)
            elif any(run.future.cancelled() for run in self.runs.values()):
                self._reconnect()
            time.sleep(POLL_S)

    def _take_events(self) -> None:
        while True:
            try:
                event = self._events.get_nowait()
            except queue.Empty:
                return
            run = self.runs.get(event.get("asset"))
            if "rss" in event:  # the nanny stopped a worker over its memory limit
                self._oom_pids.add(int(event["pid"]))
            elif run is not None and "outcome" in event:
                self._settle_outcome(run, TryOutcome.of_event(event["outcome"]))
            elif run is not None:
                start = TryStart(**event)
                run.started(start, time.monotonic())
                self.on_try(start)

    def _final(self, run: AssetRun, record: AssetRecord) -> None:
        del self.runs[run.job.name]
        run.record = record.with_(attempts=len(run.tries))
        self.on_record(run.record)

    def _fail_or_retry(self, run: AssetRun) -> None:
        if run.tries_left():
            self._submit(run)
            return
        last = run.tries[-1] if run.tries else None
        cause, error = run.failure(self._oom_pids, self.farm.timeout_s)
        self._final(run, run.record.failed(cause, error, worker=last and last.worker))

    def _settle_error(self, run: AssetRun) -> None:
        """The future failed: Dask gave up on it (KilledWorker), or it raised outside the
        bake (the job could not be unpickled)."""
        from distributed import KilledWorker

        exc = run.future.exception()
        if isinstance(exc, KilledWorker):
            run.close(Cause.WORKER_DIED)
        else:
            run.close(Cause.CRASHED, f"{type(exc).__name__}: {exc}")
        self._fail_or_retry(run)

    def _settle_outcome(self, run: AssetRun, outcome: TryOutcome) -> None:
        """A try's outcome, from its event. One of a try already given up on (timed out) is
        too late; the future is released either way, so Dask never runs it again."""
        current = run.current()
        if outcome.number and (current is None or current.number != outcome.number):
            return
        self.client.cancel(run.future)
        if outcome.number == 0:  # no try was left: the one before it died
            run.close(Cause.WORKER_DIED)
            self._fail_or_retry(run)
        elif outcome.status is Status.BAKED:
            run.close(None)
            self._final(run, run.record.with_(status=Status.BAKED, seconds=outcome.seconds,
                                              worker=outcome.worker))
        elif outcome.cause is Cause.CRASHED:
            run.close(Cause.CRASHED, outcome.error)
            self._fail_or_retry(run)
        else:  # bad input, a full disk: final on the try where it happened
            run.close(outcome.cause)
            self._final(run, run.record.failed(outcome.cause, outcome.error,
                                               seconds=outcome.seconds, worker=outcome.worker))

    def _check_timeouts(self) -> None:
        limit = self.farm.timeout_s
        for run in list(self.runs.values()):
            current = run.current()
            if limit and current and time.monotonic() - current.started > limit:
                self.client.cancel(run.future)
                self._restart(current.worker)
                run.close(Cause.TIMED_OUT)
                self._fail_or_retry(run)

    def _restart(self, worker: str) -> None:
        """Restart a worker stuck in a bake (its nanny makes a new process), without
        waiting for it here."""
        def restart():
            with contextlib.suppress(Exception):
                self.client.restart_workers([worker], raise_for_error=False)

        threading.Thread(target=restart, name="cloudbake-restart", daemon=True).start()

    def _reconnect(self) -> None:
        """The scheduler went away (Dask cancelled our futures): wait for it to come back,
        then submit again what did not finish."""
        address = self.address
        deadline = time.monotonic() + self.farm.reconnect_s
        self._detach()
        while True:
            try:
                self._attach(_connect(address, max(1.0, deadline - time.monotonic())))
                break
            except SchedulerUnavailable:
                if time.monotonic() >= deadline:
                    raise SchedulerUnavailable(
                        f"lost the connection to the Dask scheduler at {address}; it was not "
                        f"back within {self.farm.reconnect_s:g} s") from None
        for run in list(self.runs.values()):
            run.close(None)  # whatever the lost try did, it is not counted against the asset
            if output_key(run.job.output) == run.record.key:
                self._final(run, run.record.with_(status=Status.BAKED))  # done; result lost
            else:
                run.submissions -= 1
                self._submit(run)
