"""many/engine.py's one piece that runs without a batch: a dropped Dask Client whose IOLoop
has stopped is quiet (its __del__ would print "IOLoop is closed" with a traceback), while
every other unraisable exception is still printed. In a process of its own, with a real
scheduler (an in-process LocalCluster) and a real Client."""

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
from cloudbake.many.engine import _quiet_dead_clients
if {quiet}:
    _quiet_dead_clients()
    _quiet_dead_clients()  # once only: the hook is not stacked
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
