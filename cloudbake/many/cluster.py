"""The embedded cluster: a LocalCluster's scheduler, and worker processes kept at strength.

LocalCluster starts all its workers at once and fails as a whole when one dies while it
starts ("Nanny failed to start"). Here the scheduler comes up alone and each worker is its
own Dask `Nanny` (which restarts its worker process when it dies); a nanny that fails to
start, or cannot restart its worker, is replaced. The run goes on with the workers it has,
and fails only when worker after worker cannot start with none running. Every worker
process this starts is gone when the block ends.

A terminal's Ctrl-C reaches the whole process group. A worker process still importing Dask
would print its KeyboardInterrupt, so worker processes begin life with SIGINT and SIGTERM
blocked: the threads that spawn them (the cluster's IO loop and the threads it starts)
block both, and a spawned process inherits its parent thread's mask across exec. The
worker's preload (`worker_setup`) then ignores SIGINT and unblocks both; bake-many stops
its workers itself.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import signal
import warnings
from concurrent.futures import Future, wait

import psutil

#: Consecutive worker starts that may fail, with no worker running, before the run gives up.
START_FAILURES_PER_WORKER = 3
#: Seconds a nanny gets to stop its worker process before the process is killed.
CLOSE_S = 3


#: The signals a worker process is born blocking (see the module).
BLOCKED_AT_BIRTH = (signal.SIGINT, signal.SIGTERM)


class ClusterFailed(Exception):
    """The embedded cluster could not start (its scheduler, or any worker)."""


@contextlib.contextmanager
def _signal_mask_kept():
    """This thread's signal mask, as it was, after the block."""
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, ())
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _start_resource_tracker() -> None:
    """multiprocessing's resource tracker, started here: the first spawn starts it, and
    CPython then unblocks SIGINT and SIGTERM in the spawning thread for good
    (`resource_tracker.ensure_running`), which would undo BLOCKED_AT_BIRTH."""
    from multiprocessing import resource_tracker

    with _signal_mask_kept():
        resource_tracker.ensure_running()


def _cause(exc: BaseException) -> str:
    """The innermost reason of a start failure, as one line ("RuntimeError: Nanny failed to
    start" says less than what it was raised from)."""
    while (exc.__cause__ or exc.__context__) is not None:
        exc = exc.__cause__ or exc.__context__
    return " ".join(f"{type(exc).__name__}: {exc}".split())


class EmbeddedCluster:
    """A scheduler in this process and `workers` nannies, each running one worker process
    with one thread and `resources`, under `memory_limit` (Dask's own, per worker; default
    "auto": the machine's memory shared among its cores)."""

    def __init__(self, workers: int, resources: dict, memory_limit: str | None = None):
        from distributed import LocalCluster

        self.target = workers
        self._options = {"nthreads": 1, "resources": resources, "dashboard": False,
                         "silence_logs": logging.CRITICAL,
                         "memory_limit": memory_limit or "auto",
                         "preload": ["cloudbake.many.worker_setup"]}
        try:
            _start_resource_tracker()
            with warnings.catch_warnings(), _signal_mask_kept():
                warnings.simplefilter("ignore")  # its HTTP server's "port 8787 is in use"
                signal.pthread_sigmask(signal.SIG_BLOCK, BLOCKED_AT_BIRTH)  # its IO loop's
                self._cluster = LocalCluster(n_workers=0, processes=True,
                                             dashboard_address=None,
                                             silence_logs=logging.CRITICAL)
        except Exception as exc:  # its scheduler could not start (e.g. no scratch folder)
            raise ClusterFailed(f"the embedded Dask cluster could not start: "
                                f"{_cause(exc)}") from None
        self._loop = self._cluster.loop.asyncio_loop
        self._nannies: list = []
        self._starting: list[Future] = []
        self._pids: set[int] = set()
        self.failures = 0  #: consecutive failed starts
        self.last_error = ""
        self.supervise()

    @property
    def running(self) -> int:
        """Workers running now (their nannies started and up)."""
        return len(self._nannies)

    @property
    def address(self) -> str:
        return str(self._cluster.scheduler_address)

    async def _start_nanny(self):
        from distributed import Nanny

        nanny = Nanny(self.address, **self._options)
        try:
            await nanny
        except BaseException:
            with contextlib.suppress(Exception):
                await nanny.close(timeout=CLOSE_S)
            raise
        return nanny

    def _collect_starts(self) -> None:
        for started in [f for f in self._starting if f.done()]:
            self._starting.remove(started)
            try:
                self._nannies.append(started.result())
                self.failures = 0
            except Exception as exc:  # the worker process died or could not start
                self.failures += 1
                self.last_error = _cause(exc)

    def supervise(self) -> None:
        """Replace the nannies that failed; raise ClusterFailed when none can start."""
        from distributed.core import Status

        self._collect_starts()
        for nanny in [n for n in self._nannies if n.status != Status.running]:
            self._nannies.remove(nanny)  # it could not restart its worker and closed
        for nanny in self._nannies:
            if nanny.pid:
                self._pids.add(nanny.pid)
        if not self._nannies and self.failures >= START_FAILURES_PER_WORKER * self.target:
            raise ClusterFailed(f"the embedded Dask cluster could not start: {self.failures} "
                                f"worker processes in a row failed to start "
                                f"({self.last_error or 'no reason given'})")
        while len(self._nannies) + len(self._starting) < self.target:
            self._starting.append(asyncio.run_coroutine_threadsafe(self._start_nanny(),
                                                                   self._loop))

    def close(self) -> None:
        """Stop every worker process and the scheduler; kill what does not stop in time."""
        async def stop_all():
            await asyncio.gather(*(n.close(timeout=CLOSE_S) for n in self._nannies),
                                 return_exceptions=True)

        wait(self._starting, timeout=CLOSE_S)  # a nanny half started: let it finish, close it
        for started in self._starting:
            with contextlib.suppress(Exception):
                self._nannies.append(started.result(timeout=0))
        for nanny in self._nannies:
            if nanny.pid:
                self._pids.add(nanny.pid)
        with contextlib.suppress(Exception):
            asyncio.run_coroutine_threadsafe(stop_all(), self._loop).result(CLOSE_S * 2)
        with contextlib.suppress(Exception):
            self._cluster.close(timeout=CLOSE_S)
        for pid in self._pids:  # only the worker processes this cluster started
            with contextlib.suppress(psutil.Error):
                process = psutil.Process(pid)
                if process.ppid() == os.getpid():  # still our child, not a reused pid
                    process.kill()
                    process.wait(CLOSE_S)
