"""Dask distributed, and nothing of our own: one task per asset, retries, restarts, resources.

- No scheduler address: an embedded LocalCluster of worker processes (one thread each, each
  under a nanny that restarts it if it dies), every worker declaring `render=1`.
- A scheduler address: an existing cluster; we only submit and collect.
- A crash (an exception) is retried by Dask up to `retries` times (`Client.submit(retries=)`);
  a worker process that dies is restarted by its nanny and the scheduler re-runs the task
  elsewhere until `distributed.scheduler.allowed-failures` is used up (the embedded cluster
  sets it to `retries`; an existing scheduler keeps its own setting), then KilledWorker.
"""

from __future__ import annotations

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
def dask_client(scheduler: str | None, workers: int, retries: int) -> Iterator:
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
    with dask.config.set({"distributed.scheduler.allowed-failures": retries}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               resources={RENDER_RESOURCE: 1}, dashboard_address=None,
                               silence_logs=logging.ERROR)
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


def run_jobs(client, jobs: list[BakeJob], retries: int, on_outcome: OnOutcome) -> None:
    """Submit one task per job and report each as it completes.

    Raises SchedulerUnavailable once the scheduler has gone away (after reporting every job
    it did not finish with outcome None).
    """
    from distributed import as_completed

    run = uuid.uuid4().hex[:8]  # keys unique per run: a long-lived scheduler sees many runs
    resources = _render_resources(client)
    futures = {client.submit(bake_asset, job, key=f"cloudbake-bake-{job.name}-{run}",
                             pure=False, retries=retries, resources=resources): job
               for job in jobs}
    lost = False
    for future in as_completed(futures):
        job = futures.pop(future)
        if future.cancelled():
            lost = True
            on_outcome(job, None)
        elif future.status == "error":
            on_outcome(job, future.exception())
        else:
            on_outcome(job, future.result())
    if lost:
        raise SchedulerUnavailable(f"lost the connection to the Dask scheduler at "
                                   f"{client.scheduler.address}")
