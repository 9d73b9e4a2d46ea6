"""Loaded by each worker process of the embedded cluster as it starts (a Dask preload); and
the quiet end of dead Dask clients, for bake-many's process and its workers alike.

A terminal's Ctrl-C reaches the whole process group, so the worker processes too; each
would print its own KeyboardInterrupt traceback. bake-many stops them itself (its nannies
close them), so they ignore SIGINT. They were born with SIGINT and SIGTERM blocked (see
many/cluster.py), so a Ctrl-C during their imports waited; ignoring SIGINT discards it, and
SIGTERM (the nanny's terminate) works again once unblocked.
"""

from __future__ import annotations

import signal
import sys


def quiet_dead_clients() -> None:
    """A Client dropped once its IOLoop has stopped (one whose close a signal cut short, or a
    worker's own client as its nanny stops it) closes itself again in __del__ and prints
    "IOLoop is closed" as an ignored exception with its traceback, to the stderr the workers
    share with bake-many. There is nothing left to close then: that one message is dropped;
    every other unraisable exception goes to the hook there was before. Installed once."""
    previous = sys.unraisablehook
    if getattr(previous, "cloudbake_quiet_clients", False):
        return

    def hook(unraisable) -> None:
        owner = getattr(unraisable.object, "__qualname__", "")
        if not (owner == "Client.__del__" and isinstance(unraisable.exc_value, RuntimeError)
                and str(unraisable.exc_value) == "IOLoop is closed"):
            previous(unraisable)

    hook.cloudbake_quiet_clients = True
    sys.unraisablehook = hook


def dask_setup(worker) -> None:  # noqa: ARG001 (Dask's preload hook takes the worker)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, (signal.SIGINT, signal.SIGTERM))
    quiet_dead_clients()
