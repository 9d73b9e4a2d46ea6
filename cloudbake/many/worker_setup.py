"""Loaded by each worker process of the embedded cluster as it starts (a Dask preload).

A terminal's Ctrl-C reaches the whole process group, so the worker processes too; each
would print its own KeyboardInterrupt traceback. bake-many stops them itself (its nannies
close them), so they ignore SIGINT. They were born with SIGINT and SIGTERM blocked (see
many/cluster.py), so a Ctrl-C during their imports waited; ignoring SIGINT discards it, and
SIGTERM (the nanny's terminate) works again once unblocked.
"""

from __future__ import annotations

import signal


def dask_setup(worker) -> None:  # noqa: ARG001 (Dask's preload hook takes the worker)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, (signal.SIGINT, signal.SIGTERM))
