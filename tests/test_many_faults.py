"""bake-many under real faults: a worker process killed mid-bake, an asset whose worker dies
on every try, separate `dask scheduler` / `dask worker` processes, the scheduler going away.
Nothing is mocked: processes are really killed (SIGKILL), every wait is bounded."""

from __future__ import annotations

import os
import signal
import subprocess
import threading

import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.many import bake_many
from cloudbake.many.keys import output_key
from tests.many_support import (
    BIN,
    TINY,
    WAIT_S,
    dask_processes,
    folder_bytes,
    free_port,
    kill_tree,
    log_attempts,
    make_assets,
    read_summary,
    statuses,
)

# slow: Dask clusters and worker processes
pytestmark = pytest.mark.slow

distributed = pytest.importorskip("distributed", reason="bake-many needs the 'many' extra")


def alone(tmp_path, stage, *options) -> dict[str, bytes]:
    out = tmp_path / "alone" / stage.stem
    result = CliRunner().invoke(cli, ["bake", str(stage), "-o", str(out), *options])
    assert result.exit_code == 0, result.output
    return folder_bytes(out)


def in_thread(**kwargs) -> tuple[threading.Thread, dict]:
    """bake_many(**kwargs) running in a thread; its summary lands in the dict."""
    done: dict = {}
    thread = threading.Thread(target=lambda: done.update(bake_many(**kwargs)), daemon=True)
    thread.start()
    return thread, done


def test_killed_worker_is_restarted_and_the_asset_rebaked_whole(tmp_path):
    (stage,) = make_assets(tmp_path / "in", 1, particles=3000)
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        thread, done = in_thread(inputs=[str(stage)], outroot=out,
                                 scheduler=cluster.scheduler_address,
                                 overrides={"bake": {"frames": 4, "tile": 64}})
        log = out / "logs" / "c1.log"
        (address, pid), = wait_for_tries(log, 1)
        assert client.run(os.getpid) == {address: pid}  # the worker running the bake
        os.kill(pid, signal.SIGKILL)
        thread.join(WAIT_S)
        assert not thread.is_alive()
    (record,) = done["assets"]
    assert record["status"] == "baked" and record["attempts"] == 2
    tries = log_attempts(log)
    assert len(tries) == 2 and tries[1][1] != pid  # re-run in a new process (nanny restart)
    first_try = log.read_text().split("attempt 2")[0]
    assert "baked" not in first_try  # it really died mid-bake
    assert folder_bytes(out / "c1") == alone(tmp_path, stage, "--frames", "4", "--tile", "64")


def wait_for_tries(log, count: int) -> list[tuple[str, int]]:
    from tests.many_support import wait_for

    return wait_for(lambda: log_attempts(log)[:count] if len(log_attempts(log)) >= count
                    else None, f"{count} tries in {log}")


def test_asset_whose_worker_dies_every_try_fails_after_retries_and_the_rest_finish(tmp_path):
    heavy = make_assets(tmp_path / "in", 1, particles=6000)[0]
    light = make_assets(tmp_path / "in", 2, first_seed=2)
    out = tmp_path / "out"
    thread, done = in_thread(inputs=[str(heavy), *map(str, light)], outroot=out, workers=2,
                             retries=1, overrides={"bake": {"frames": 4, "tile": 64}})
    log, killed = out / "logs" / "c1.log", set()
    while thread.is_alive():  # every try of c1 dies: SIGKILL its worker as it starts
        for _address, pid in log_attempts(log):
            if pid not in killed:
                killed.add(pid)
                os.kill(pid, signal.SIGKILL)
        thread.join(0.01)
    assert statuses(done) == {"c1": "failed", "c2": "baked", "c3": "baked"}
    c1 = next(r for r in done["assets"] if r["name"] == "c1")
    assert c1["attempts"] == 2 == len(killed)  # the first try and --retries 1
    assert "died during each of its 2 tries" in c1["error"] and not (out / "c1").exists()
    assert read_summary(out) == done


def test_bakes_through_separate_dask_scheduler_and_worker_processes(tmp_path):
    stages = make_assets(tmp_path / "in", 2)
    out = tmp_path / "out"
    with dask_processes(workers=1, resources="render=1") as cluster:
        result = CliRunner().invoke(cli, ["bake-many", *map(str, stages), "-o", str(out),
                                          "--scheduler", cluster["address"], *TINY])
    assert result.exit_code == 0, result.output
    summary = read_summary(out)
    assert summary["engine"]["scheduler"] == cluster["address"]
    assert summary["engine"]["workers"] == 1
    assert statuses(summary) == {"c1": "baked", "c2": "baked"}
    for stage in stages:
        assert folder_bytes(out / stage.stem) == alone(tmp_path, stage, *TINY)


def test_scheduler_going_away_is_a_clear_error_and_a_summary(tmp_path):
    make_assets(tmp_path / "in", 4, particles=3000)
    out = tmp_path / "out"
    with dask_processes(workers=1) as cluster:
        run = subprocess.Popen(
            [str(BIN / "cloudbake"), "bake-many", str(tmp_path / "in"), "-o", str(out),
             "--scheduler", cluster["address"], "--frames", "4", "--tile", "64"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            wait_until_baked(out, 1)
            kill_tree(cluster["scheduler"])
            _, stderr = run.communicate(timeout=WAIT_S)
        finally:
            kill_tree(run)
    assert run.returncode == 1
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1].startswith(
        f"cloudbake: error: lost the connection to the Dask scheduler at {cluster['address']}")
    summary = read_summary(out)
    assert summary["error"] and summary["totals"]["baked"] >= 1
    for record in summary["assets"]:
        if record["status"] == "baked":
            assert (out / record["name"] / "report.json").is_file()
        else:
            assert record["error"] == "not finished: the Dask scheduler went away"
            # a disconnected worker may still finish its bake later: whole, never partial
            assert not (out / record["name"]).exists() or output_key(out / record["name"])


def wait_until_baked(out, count: int) -> None:
    from tests.many_support import wait_for

    wait_for(lambda: len([p for p in out.glob("c*") if (p / "report.json").exists()]) >= count,
             f"{count} finished bake(s) in {out}")


def test_unreachable_scheduler_is_one_line_and_a_summary(tmp_path):
    (stage,) = make_assets(tmp_path / "in", 1)
    address = f"tcp://127.0.0.1:{free_port()}"
    result = CliRunner().invoke(cli, ["bake-many", str(stage), "-o", str(tmp_path / "out"),
                                      "--scheduler", address, *TINY])
    assert result.exit_code == 1
    assert f"cannot reach the Dask scheduler at {address}" in result.stderr
    summary = read_summary(tmp_path / "out")
    assert statuses(summary) == {"c1": "failed"}
    assert summary["totals"]["failed"] == 1 and summary["error"].startswith("cannot reach")
    assert summary["assets"][0]["error"] == summary["error"]


def test_each_worker_process_keeps_one_gl_context_for_its_life(tmp_path):
    stages = make_assets(tmp_path / "in", 3)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        summary = bake_many([str(s) for s in stages], tmp_path / "out",
                            scheduler=cluster.scheduler_address,
                            overrides={"bake": {"frames": 2, "tile": 32}})
        # by value (a lambda): the worker need not import this test module
        contexts = client.run(lambda: __import__("cloudbake.gl.context", fromlist=["x"])
                              .shared_context.cache_info()._asdict())
    assert statuses(summary) == {"c1": "baked", "c2": "baked", "c3": "baked"}
    (info,) = contexts.values()
    assert info["misses"] == 1 and info["hits"] >= 2  # made by the first bake, then reused


def test_a_crash_on_every_try_is_retried_then_fails_alone(tmp_path):
    """A real exception that is not bad input: the disk fills while the bake writes (a 48 KiB
    tmpfs holds the logs and the summary, not the outputs)."""
    (stage,) = make_assets(tmp_path / "in", 1)
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=48k", "tmpfs", str(disk)],
                             capture_output=True)
    if mounted.returncode:
        pytest.skip("filling a disk needs a tmpfs mount (root with CAP_SYS_ADMIN): "
                    f"{mounted.stderr.decode().strip()}")
    try:
        summary = bake_many([str(stage)], disk / "out", workers=1, retries=1,
                            overrides={"bake": {"frames": 2, "tile": 32}})
        on_disk = read_summary(disk / "out")
        left = sorted(p.name for p in (disk / "out").iterdir())
    finally:
        subprocess.run(["umount", str(disk)], check=True)
    (record,) = summary["assets"]
    assert record["status"] == "failed" and record["attempts"] == 2  # --retries 1: 2 tries
    assert record["error"].startswith("crashed on each of 2 tries: ")
    assert "No space left on device" in record["error"] and "\n" not in record["error"]
    assert on_disk == summary and left == ["logs", "summary.json"]  # no partial output
