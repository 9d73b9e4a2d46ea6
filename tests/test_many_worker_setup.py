"""many/worker_setup.quiet_dead_clients (bake-many's process and its workers): a dropped
Dask Client whose IOLoop has stopped is quiet (its __del__ would print "IOLoop is closed" with
a traceback), while every other unraisable exception is still printed. In a process of its
own, with a real scheduler (an in-process LocalCluster) and a real Client."""

from __future__ import annotations

import subprocess
import sys

import pytest

pytest.importorskip("distributed", reason="bake-many needs the 'many' extra (Dask distributed)")
pytestmark = pytest.mark.slow  # a Dask scheduler, two interpreters

SCRIPT = """
import gc, warnings
warnings.simplefilter("ignore")
from distributed import Client, LocalCluster
from cloudbake.many.worker_setup import quiet_dead_clients
if {quiet}:
    quiet_dead_clients()
    quiet_dead_clients()  # once only: the hook is not stacked
cluster = LocalCluster(n_workers=0, processes=False, dashboard_address=None)
client = Client(cluster.scheduler_address, set_as_default=False)
client._loop_runner.stop()  # its IOLoop gone, as after a close a signal cut short
del client
gc.collect()
class Other:
    def __del__(self):
        raise ValueError("not Dask's")
Other()
gc.collect()
cluster.close()
"""


def _stderr(quiet: bool) -> str:
    done = subprocess.run([sys.executable, "-c", SCRIPT.format(quiet=quiet)],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    return done.stderr


def test_a_dead_client_is_quiet_and_other_unraisables_are_not():
    loud = _stderr(False)
    assert "IOLoop is closed" in loud  # what happens without it (the oracle of the scene)
    quiet = _stderr(True)
    assert "IOLoop is closed" not in quiet and "Client.__del__" not in quiet, quiet
    assert "ValueError: not Dask's" in quiet


def _worker_state() -> dict:
    import signal

    return {"quiet": getattr(sys.unraisablehook, "cloudbake_quiet_clients", False),
            "sigint": signal.getsignal(signal.SIGINT) is signal.SIG_IGN,
            "blocked": sorted(int(s) for s in signal.pthread_sigmask(signal.SIG_BLOCK, ()))}


def test_the_embedded_clusters_workers_run_the_preload():
    """Each worker of bake-many's embedded cluster ignores SIGINT, blocks neither SIGINT nor
    SIGTERM any more (it was born blocking both), and is quiet about its dead clients."""
    from distributed import Client

    from cloudbake.many.cluster import EmbeddedCluster

    cluster = EmbeddedCluster(1, {"render": 1})
    try:
        client = Client(cluster.address, set_as_default=False, timeout=60)
        try:
            client.wait_for_workers(1, timeout=120)
            states = list(client.run(_worker_state).values())
        finally:
            client.close()
    finally:
        cluster.close()
    assert states == [{"quiet": True, "sigint": True, "blocked": []}]
