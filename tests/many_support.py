"""Helpers for the bake-many tests: tiny generated assets, folder comparison, real Dask
processes on 127.0.0.1 (always torn down), bounded waits."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

from cloudbake import api

#: Options that keep every test bake tiny (2 cores, a shared machine).
TINY = ["--frames", "2", "--tile", "32"]
BIN = Path(sys.executable).parent
#: The upper bound of every wait in these tests: only a hang ever reaches it.
WAIT_S = 180


def make_assets(folder: Path, count: int, particles: int = 200, first_seed: int = 1
                ) -> list[Path]:
    """`count` generated cumulus stages c<seed>.usda in `folder` (each different)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for seed in range(first_seed, first_seed + count):
        path = folder / f"c{seed}.usda"
        api.generate("cumulus", str(path), seed=seed, particles=particles)
        paths.append(path)
    return paths


def folder_bytes(folder: Path) -> dict[str, bytes]:
    """Every file under `folder` by relative path, with its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def read_summary(outroot: Path) -> dict:
    return json.loads((outroot / "summary.json").read_text(encoding="utf-8"))


def statuses(summary: dict) -> dict[str, str]:
    return {r["name"]: r["status"] for r in summary["assets"]}


def staging_left(outroot: Path) -> list[Path]:
    """Staging folders of unfinished bakes (output.staged_directory's `.NAME.*.partial`)."""
    return sorted(outroot.glob(".*.partial"))


def wait_for(condition: Callable[[], object], what: str, timeout: float = WAIT_S,
             interval: float = 0.01):
    """Poll until `condition()` is truthy; its value. Fails the test after `timeout`."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def kill_tree(process: subprocess.Popen) -> None:
    """SIGKILL a process started with start_new_session=True and everything in its group."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=WAIT_S)


@contextlib.contextmanager
def dask_processes(workers: int = 1, resources: str | None = "render=1",
                   port: int | None = None) -> Iterator[dict]:
    """`dask scheduler` (on `port`, default a free one) and `dask worker` as separate
    processes on 127.0.0.1; yields {"address", "scheduler", "worker"} (the Popen objects)
    and kills both afterwards."""
    port = port or free_port()
    address = f"tcp://127.0.0.1:{port}"
    started: list[subprocess.Popen] = []
    try:
        started.append(subprocess.Popen(
            [str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
             "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True))
        worker_args = [str(BIN / "dask"), "worker", address, "--nworkers", str(workers),
                       "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"]
        if resources:
            worker_args += ["--resources", resources]
        started.append(subprocess.Popen(worker_args, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, start_new_session=True))
        _wait_for_workers(address, workers)
        yield {"address": address, "scheduler": started[0], "worker": started[1]}
    finally:
        for process in reversed(started):
            kill_tree(process)


def _wait_for_workers(address: str, count: int) -> None:
    from distributed import Client

    with Client(address, timeout=WAIT_S) as client:
        client.wait_for_workers(count, timeout=WAIT_S)
