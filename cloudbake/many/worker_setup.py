"""Loaded by each worker process of the embedded cluster as it starts (a Dask preload).

A terminal's Ctrl-C reaches the whole process group, so the worker processes too; each
would print its own KeyboardInterrupt traceback. bake-many stops them itself (its nannies
close them), so they ignore SIGINT.
"""

from __future__ import annotations

import signal


def dask_setup(worker) -> None:  # noqa: ARG001 (Dask's preload hook takes the worker)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
