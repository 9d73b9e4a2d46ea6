"""Dask distributed, and nothing of our own: one task per asset, retries, restarts, resources.

- No scheduler address: an embedded LocalCluster of worker processes (one thread each, each
  under a nanny that restarts it if it dies), every worker declaring `render=1`.
- A scheduler address: an existing cluster; we only submit and collect.
- A crash (an exception) is retried by Dask up to `retries` times (`Client.submit(retries=)`).
- A worker process that dies is restarted by its nanny and the scheduler re-runs its tasks
  elsewhere. Dask blames a death on every task assigned to that worker, also those only
  waiting there (bakes have resource restrictions, so the scheduler assigns them eagerly), and
  fails a task blamed more than `distributed.scheduler.allowed-failures` times (KilledWorker).
  So an innocent bake is not failed for its neighbour's crashes, the embedded cluster allows
  as many deaths as all tries of all bakes, and the task itself ends an asset whose
  `retries + 1` tries each died (it counts the tries that really started, in the asset's log).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import uuid
from collections.abc import Callable, Iterator

from cloudbake.many.task import BakeJob, bake_asset

#: Seconds to reach a scheduler, and to keep trying once it has gone away.
CONNECT_TIMEOUT_S = 10
#: The worker resource a bake asks for where the cluster declares it (one bake per GPU).
RENDER_RESOURCE = "render"

#: Called with (job, outcome): outcome is the task's record, or an exception, or None when
#: the scheduler went away first.
OnOutcome = Callable[[BakeJob, "dict | BaseException | None"], None]


class SchedulerUnavailable(Exception):
    """The scheduler could not be reached, or went away during the run."""


@contextlib.contextmanager
def dask_client(scheduler: str | None, workers: int, allowed_failures: int) -> Iterator:
    """A Client on the given scheduler, or on an embedded LocalCluster of `workers`."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise SchedulerUnavailable(f"cannot reach the Dask scheduler at {scheduler} "
                                       f"({exc})") from None
        try:
            yield client
        finally:
            with contextlib.suppress(Exception):
                client.close(timeout=CONNECT_TIMEOUT_S)
        return
    with dask.config.set({"distributed.scheduler.allowed-failures": allowed_failures}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               resources={RENDER_RESOURCE: 1}, dashboard_address=None,
                               silence_logs=logging.CRITICAL)  # in the summary
        try:
            with Client(cluster) as client:
                yield client
        finally:
            cluster.close()


def worker_count(client) -> int:
    return len(client.scheduler_info().get("workers", {}))


def _render_resources(client) -> dict | None:
    """{render: 1} if any worker declares it (then only those run bakes), else None."""
    declared = any(RENDER_RESOURCE in (w.get("resources") or {})
                   for w in client.scheduler_info().get("workers", {}).values())
    return {RENDER_RESOURCE: 1} if declared else None


def _outcome(future):
    """The task's record, its exception, or None if the scheduler went away first."""
    from distributed.comm import CommClosedError

    if future.cancelled():
        return None
    try:
        return future.exception() if future.status == "error" else future.result()
    except (CommClosedError, OSError, TimeoutError, asyncio.CancelledError):
        return None


def run_jobs(client, jobs: list[BakeJob], retries: int, on_outcome: OnOutcome) -> None:
    """Submit one task per job and report each as it completes.

    Raises SchedulerUnavailable once the scheduler has gone away (after reporting every job
    it did not finish with outcome None).
    """
    from distributed import as_completed
    from distributed.comm import CommClosedError

    run = uuid.uuid4().hex[:8]  # keys unique per run: a long-lived scheduler sees many runs
    resources = _render_resources(client)
    futures = {client.submit(bake_asset, job, key=f"cloudbake-bake-{job.name}-{run}",
                             pure=False, retries=retries, resources=resources): job
               for job in jobs}
    lost = False
    try:
        for future in as_completed(futures):
            outcome = _outcome(future)
            lost = lost or outcome is None
            on_outcome(futures.pop(future), outcome)
    except (CommClosedError, OSError, TimeoutError):
        lost = True
    for job in futures.values():  # what the scheduler took with it
        on_outcome(job, None)
    if lost or futures:
        raise SchedulerUnavailable(f"lost the connection to the Dask scheduler at "
                                   f"{client.scheduler.address}")
