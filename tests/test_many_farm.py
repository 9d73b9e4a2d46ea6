"""The faults a farm brings (issue 26, README "Faults"), each through the `cloudbake` command
in its own process group, as a user runs it: workers killed while the cluster starts, a
cluster that cannot start, a bake that hangs and one over its memory limit, a scheduler that
restarts, SIGINT and SIGTERM, a disk that fills. Nothing is mocked: processes are really
killed, the pipe really blocks, Dask's nanny really stops the worker over its limit, the
tmpfs really fills. Every run's stderr is checked for tracebacks, its summary against the
schema, its folder for staging left behind."""

from __future__ import annotations

import contextlib
import os
import random
import signal
import subprocess
import threading
import time

import psutil
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.many.keys import output_key
from cloudbake.schemas import validation_errors
from tests.many_support import (
    BIN,
    TINY,
    WAIT_S,
    dask_processes,
    folder_bytes,
    kill_tree,
    make_assets,
    read_summary,
    staging_left,
    statuses,
    wait_for,
)

pytest.importorskip("distributed", reason="bake-many needs the 'many' extra (Dask distributed)")
pytestmark = pytest.mark.slow

#: Seconds within which the cluster bake-many started must be gone after it exits.
GONE_S = 5
#: Age of a worker process when the Ctrl-C lands: past Python's start, within its imports.
STARTING_S = 0.4
#: --timeout of the hanging bake: well above a tiny bake's seconds on a loaded machine.
TIMEOUT_S = 8


class Run:
    """`cloudbake bake-many ARGS` in its own session; remembers every process of its tree."""

    def __init__(self, *args, env: dict | None = None):
        self.process = subprocess.Popen(
            [str(BIN / "cloudbake"), "bake-many", *map(str, args)], stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True, start_new_session=True,
            env={**os.environ, **(env or {})})
        self.seen: set[int] = set()
        self.stderr = ""

    def tree(self) -> list[psutil.Process]:
        try:
            children = psutil.Process(self.process.pid).children(recursive=True)
        except psutil.NoSuchProcess:
            return []
        self.seen.update(p.pid for p in children)
        return children

    def finish(self) -> int:
        try:
            _, self.stderr = self.process.communicate(timeout=WAIT_S)
        finally:
            kill_tree(self.process)
        return self.process.returncode

    def assert_clean_exit(self) -> None:
        assert "Traceback" not in self.stderr, self.stderr
        wait_for(lambda: not any(_alive(pid) for pid in self.seen),
                 "every process bake-many started to be gone", timeout=GONE_S)


def _alive(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def _workers(run: Run) -> list[psutil.Process]:
    """The run's Dask worker processes (multiprocessing children of its nannies)."""
    found = []
    for process in run.tree():
        try:
            if "spawn_main" in " ".join(process.cmdline()):
                found.append(process)
        except psutil.Error:
            continue
    return found


def _valid(out) -> dict:
    summary = read_summary(out)
    assert validation_errors(summary, "summary") == []
    assert staging_left(out) == []
    return summary


def _same_as_bake(tmp_path, out, stage, *options) -> None:
    """The asset's folder is byte for byte what `cloudbake bake` writes (the oracle)."""
    alone = tmp_path / "alone" / stage.stem
    result = CliRunner().invoke(cli, ["bake", str(stage), "-o", str(alone), "-q", *options])
    assert result.exit_code == 0, result.output
    assert folder_bytes(out / stage.stem) == folder_bytes(alone)


def test_workers_killed_while_the_cluster_starts_the_run_goes_on(tmp_path):
    """The first three worker processes are SIGKILLed 0.3–3 s after they appear (issue 26's
    report: "Nanny failed to start", a traceback, nothing baked)."""
    stages = make_assets(tmp_path / "in", 3)
    out = tmp_path / "out"
    run = Run(tmp_path / "in", "-o", out, "--workers", 2, "--retries", 4, *TINY)
    killed: list[int] = []
    rng = random.Random(26)

    def kill_later(process: psutil.Process, delay: float) -> None:
        time.sleep(delay)
        with contextlib.suppress(psutil.NoSuchProcess):  # it may have died on its own
            process.kill()

    threads = []
    while run.process.poll() is None and len(killed) < 3:
        for worker in _workers(run):
            if worker.pid not in killed and len(killed) < 3:
                killed.append(worker.pid)
                threads.append(threading.Thread(target=kill_later,
                                                args=(worker, rng.uniform(0.3, 3.0))))
                threads[-1].start()
        time.sleep(0.01)
    assert run.finish() == 0, run.stderr
    for thread in threads:
        thread.join()
    run.assert_clean_exit()
    assert len(killed) == 3
    assert set(statuses(_valid(out)).values()) == {"baked"}
    _same_as_bake(tmp_path, out, stages[0], *TINY)


@pytest.mark.parametrize("fault", ["scratch", "spawn"])
def test_a_cluster_that_cannot_start_is_one_line_and_a_summary(tmp_path, fault):
    """scratch: Dask's scratch folder is a file, so its scheduler cannot make its workspace;
    spawn: Dask's config names no way to start a process, so worker after worker fails."""
    make_assets(tmp_path / "in", 2)
    scratch = tmp_path / "scratch"
    scratch.write_text("a file, not a folder")
    env, words = {
        "scratch": ({"DASK_TEMPORARY_DIRECTORY": str(scratch)}, "Not a directory"),
        "spawn": ({"DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD": "no-such-method"},
                  "6 worker processes in a row failed to start"),
    }[fault]
    out = tmp_path / "out"
    run = Run(tmp_path / "in", "-o", out, "--workers", 2, *TINY, env=env)
    assert run.finish() == 1
    run.assert_clean_exit()
    last = run.stderr.strip().splitlines()[-1]
    assert last.startswith("cloudbake: error: the embedded Dask cluster could not start: ")
    assert words in last
    summary = _valid(out)
    assert {r["cause"] for r in summary["assets"]} == {"no-cluster"}
    assert all(r["error"] == f"not baked: {summary['error']}" for r in summary["assets"])


def test_a_hanging_bake_times_out_and_fails_alone(tmp_path):
    """`hang` sublayers a named pipe nobody writes: its bake blocks in open(). Each try is
    stopped after --timeout, its worker restarted; the asset fails alone, the others bake."""
    small = make_assets(tmp_path / "in", 2)
    os.mkfifo(tmp_path / "in" / "pipe.usda")
    (tmp_path / "in" / "hang.usda").write_text('#usda 1.0\n(\n    subLayers = [@./pipe.usda@]\n)\n')
    out = tmp_path / "out"
    run = Run(tmp_path / "in" / "hang.usda", *small, "-o", out, "--workers", 2, "--retries", 1,
              "--timeout", TIMEOUT_S, *TINY)
    _watch(run)
    assert run.finish() == 1, run.stderr
    run.assert_clean_exit()  # the stuck worker processes too
    summary = _valid(out)
    assert statuses(summary) == {"hang": "failed", "c1": "baked", "c2": "baked"}, summary
    (hang,) = (r for r in summary["assets"] if r["name"] == "hang")
    assert (hang["cause"], hang["attempts"]) == ("timed-out", 2)
    assert hang["error"] == f"timed out after {TIMEOUT_S} s 2 times"
    assert summary["engine"]["timeout"] == TIMEOUT_S and not (out / "hang").exists()
    _same_as_bake(tmp_path, out, small[0], *TINY)


def test_a_bake_over_its_memory_limit_fails_alone(tmp_path):
    """`heavy` bakes 8×8 frames of 256 px (about 680 MB) under Dask's 600 MB worker limit:
    the nanny stops its worker on each try; it fails alone as out of memory."""
    jobs, small = _big_and_two_tiny(tmp_path, "heavy")
    out = tmp_path / "out"
    run = Run("--jobs", jobs, "-o", out, "--workers", 1, "--retries", 1,
              "--memory-limit", "600MB", *TINY)
    _watch(run)
    assert run.finish() == 1, run.stderr
    run.assert_clean_exit()
    summary = _valid(out)
    assert statuses(summary) == {"heavy": "failed", "c1": "baked", "c2": "baked"}, summary
    (record,) = (r for r in summary["assets"] if r["name"] == "heavy")
    assert (record["cause"], record["attempts"]) == ("out-of-memory", 2)
    assert record["error"] == "out of memory (over the worker's memory limit) 2 times"
    _same_as_bake(tmp_path, out, small[0], *TINY)


def _big_and_two_tiny(tmp_path, name: str):
    """A jobs file: the asset `name` with 8×8 frames of 256 px (about 680 MB, over 1 MiB out),
    then two tiny ones (c1, c2, the command line's options); and the tiny stages."""
    small = make_assets(tmp_path / "in", 2)
    big = make_assets(tmp_path / name, 1, first_seed=9)[0]
    jobs = tmp_path / "jobs.toml"
    jobs.write_text(f'[[asset]]\ninput = "{big}"\nname = "{name}"\n[asset.bake]\nframes = 8\n'
                    'tile = 256\n' + "".join(f'[[asset]]\ninput = "{s}"\n' for s in small))
    return jobs, small


def _watch(run: Run) -> None:
    """Remember every process of the run's tree until it exits."""
    while run.process.poll() is None:
        run.tree()
        time.sleep(0.05)


def test_a_scheduler_that_restarts_is_waited_for_and_the_run_carries_on(tmp_path):
    """`dask scheduler` is SIGKILLed once a bake is done, and started again on the same port
    with a new `dask worker` (as a farm's supervisor does): bake-many reconnects, submits
    what was not finished, and every asset is baked whole."""
    stages = make_assets(tmp_path / "in", 4, particles=3000)
    out = tmp_path / "out"
    options = ["--frames", "4", "--tile", "64"]
    with dask_processes(workers=1) as cluster:
        run = Run(tmp_path / "in", "-o", out, "--scheduler", cluster["address"],
                  "--reconnect", 60, *options)
        try:
            wait_for(lambda: any((out / s.stem / "report.json").exists() for s in stages),
                     "a finished bake")
            kill_tree(cluster["scheduler"])
            with dask_processes(workers=1, port=int(cluster["address"].rsplit(":", 1)[1])):
                assert run.finish() == 0, run.stderr
        finally:
            kill_tree(run.process)
    assert "Traceback" not in run.stderr
    summary = _valid(out)
    assert set(statuses(summary).values()) == {"baked"}
    for record in summary["assets"]:
        assert output_key(out / record["name"]) == record["key"]  # whole: its report is there
    _same_as_bake(tmp_path, out, stages[-1], *options)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_the_run_cleans_up_and_says_interrupted(tmp_path, signum):
    """SIGINT to the whole group (a terminal's Ctrl-C), SIGTERM to bake-many alone (kill, a
    batch system): exit 128 + signal within seconds, none of its processes left, no staging,
    the summary written with "interrupted" for what was not done."""
    stages = make_assets(tmp_path / "in", 12, particles=3000)
    out = tmp_path / "out"
    run = Run(tmp_path / "in", "-o", out, "--workers", 2, "--frames", "4", "--tile", "64")
    wait_for(lambda: run.tree() and any((out / s.stem / "report.json").exists()
                                        for s in stages), "a finished bake")
    run.tree()
    if signum == signal.SIGINT:
        os.killpg(run.process.pid, signum)
    else:
        os.kill(run.process.pid, signum)
    sent = time.monotonic()
    code = run.finish()
    assert code == 128 + signum, run.stderr
    assert time.monotonic() - sent < 15  # it stops, it does not finish the batch
    run.assert_clean_exit()
    assert run.stderr.strip().splitlines()[-1].startswith(
        f"cloudbake: stopped by {signal.Signals(signum).name}")
    summary = _valid(out)
    assert summary["error"] == f"interrupted by {signal.Signals(signum).name}"
    for record in summary["assets"]:
        if record["status"] == "baked":
            assert output_key(out / record["name"]) == record["key"]
        else:
            assert record["cause"] == "interrupted", record
            assert not (out / record["name"]).exists()
    assert "interrupted" in {r["cause"] for r in summary["assets"]}


def test_a_ctrl_c_while_the_workers_start_reaches_bake_many_alone(tmp_path):
    """The terminal's SIGINT reaches the whole group the moment a worker process exists,
    while it is still importing Dask: the workers start with SIGINT ignored, so none prints
    a KeyboardInterrupt; bake-many stops them itself and exits 130 with every asset
    "interrupted"."""
    make_assets(tmp_path / "in", 3)
    out = tmp_path / "out"
    run = Run(tmp_path / "in", "-o", out, "--workers", 2, *TINY)
    # Python takes a few tenths of a second to start and install its SIGINT handler; the
    # worker's imports (Dask) take a second more.
    wait_for(lambda: any(time.time() - p.create_time() > STARTING_S
                         for p in _workers(run)), "a worker process starting")
    os.killpg(run.process.pid, signal.SIGINT)
    assert run.finish() == 130, run.stderr
    run.assert_clean_exit()
    assert "KeyboardInterrupt" not in run.stderr, run.stderr
    assert run.stderr.strip().splitlines()[-1].startswith("cloudbake: stopped by SIGINT")
    summary = _valid(out)
    assert {r["cause"] for r in summary["assets"]} == {"interrupted"}, summary


@pytest.fixture
def small_disk(tmp_path):
    """A 1 MiB tmpfs (root with CAP_SYS_ADMIN only; else the test is skipped and says why)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)],
                             capture_output=True, text=True)
    if mounted.returncode:
        pytest.skip("filling a disk needs a tmpfs mount (root with CAP_SYS_ADMIN): "
                    f"{mounted.stderr.strip()}")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=True)


def test_a_full_disk_fails_the_asset_that_does_not_fit_alone(tmp_path, small_disk):
    """On a 1 MiB disk, 8×8 frames of 256 px do not fit, the tiny bakes do: the big one
    fails alone, at once (a retry would fill the disk again), and leaves nothing behind."""
    jobs, small = _big_and_two_tiny(tmp_path, "big")
    out = small_disk / "out"
    run = Run("--jobs", jobs, "-o", out, "--workers", 1, *TINY)
    assert run.finish() == 1, run.stderr
    run.assert_clean_exit()
    summary = _valid(out)
    records = {r["name"]: r for r in summary["assets"]}
    assert statuses(summary) == {"big": "failed", "c1": "baked", "c2": "baked"}
    assert records["big"]["cause"] == "disk-full" and records["big"]["attempts"] == 1
    assert records["big"]["error"].startswith("disk full: ")
    assert "No space left on device" in records["big"]["error"]
    assert sorted(p.name for p in out.iterdir()) == ["c1", "c2", "logs", "summary.json"]
    _same_as_bake(tmp_path, out, small[0], *TINY)


def test_a_disk_too_full_for_the_summary_is_one_line(tmp_path, small_disk):
    """The disk is full before the run: no bake and no summary can be written; bake-many
    says so in one line and exits 1."""
    make_assets(tmp_path / "in", 1)
    out = small_disk / "out"
    (out / "logs").mkdir(parents=True)
    filler = small_disk / "filler"
    with open(filler, "wb") as stream, pytest.raises(OSError):
        while True:
            stream.write(b"\0" * 65536)
            stream.flush()
    run = Run(tmp_path / "in", "-o", out, "--workers", 1, *TINY)
    assert run.finish() == 1, run.stderr
    run.assert_clean_exit()
    assert run.stderr.strip().splitlines()[-1] == (
        f"cloudbake: error: {out / 'summary.json'}: cannot write the summary (No space left "
        "on device)")
    assert staging_left(out) == [] and not (out / "summary.json").exists()
