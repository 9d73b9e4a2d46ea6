"""bake-many under real faults: a worker process killed mid-bake, an asset whose worker dies
on every try, separate `dask scheduler` / `dask worker` processes, the scheduler going away.
Nothing is mocked: processes are really killed (SIGKILL), every wait is bounded. (More
faults, each through the CLI: test_many_farm.py.)"""

from __future__ import annotations

import os
import signal
import subprocess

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
    make_assets,
    read_summary,
    statuses,
)

distributed = pytest.importorskip("distributed", reason="bake-many needs the 'many' extra")
pytestmark = pytest.mark.slow  # Dask clusters and whole CLI processes


def alone(tmp_path, stage, *options) -> dict[str, bytes]:
    out = tmp_path / "alone" / stage.stem
    result = CliRunner().invoke(cli, ["bake", str(stage), "-o", str(out), *options])
    assert result.exit_code == 0, result.output
    return folder_bytes(out)


class Killer:
    """An on_try callback that SIGKILLs the worker process of the tries it is told to, as
    they start (their pids come from the tries' start events, not from any log)."""

    def __init__(self, asset: str, tries: int):
        self.asset, self.tries, self.killed = asset, tries, []

    def __call__(self, start) -> None:
        if start.asset == self.asset and len(self.killed) < self.tries:
            self.killed.append(start.pid)
            os.kill(start.pid, signal.SIGKILL)


def test_killed_worker_is_restarted_and_the_asset_rebaked_whole(tmp_path):
    (stage,) = make_assets(tmp_path / "in", 1, particles=3000)
    out, killer, seen = tmp_path / "out", Killer("c1", 1), []
    summary = bake_many([str(stage)], out, workers=1, overrides={"bake": {"frames": 4,
                        "tile": 64}}, on_try=lambda start: (seen.append(start), killer(start)))
    (record,) = summary["assets"]
    assert record["status"] == "baked" and record["attempts"] == 2 and record["cause"] is None
    assert [s.number for s in seen] == [1, 2] and seen[1].pid != seen[0].pid  # nanny restart
    first_try = (out / "logs" / "c1.log").read_text().split("attempt 2")[0]
    assert "baked" not in first_try  # it really died mid-bake
    assert folder_bytes(out / "c1") == alone(tmp_path, stage, "--frames", "4", "--tile", "64")


def test_asset_whose_worker_dies_every_try_fails_after_retries_and_the_rest_finish(tmp_path):
    heavy = make_assets(tmp_path / "in", 1, particles=6000)[0]
    light = make_assets(tmp_path / "in", 2, first_seed=2)
    out, killer = tmp_path / "out", Killer("c1", 99)  # every try of c1 dies as it starts
    done = bake_many([str(heavy), *map(str, light)], out, workers=2, retries=1,
                     overrides={"bake": {"frames": 4, "tile": 64}}, on_try=killer)
    assert statuses(done) == {"c1": "failed", "c2": "baked", "c3": "baked"}
    c1 = next(r for r in done["assets"] if r["name"] == "c1")
    assert c1["attempts"] == 2 == len(killer.killed)  # the first try and --retries 1
    assert c1["cause"] == "worker-died" and c1["error"] == "worker died 2 times"
    assert not (out / "c1").exists() and read_summary(out) == done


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
             "--scheduler", cluster["address"], "--reconnect", "2", "--frames", "4",
             "--tile", "64"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            wait_until_baked(out, 1)
            kill_tree(cluster["scheduler"])
            _, stderr = run.communicate(timeout=WAIT_S)
        finally:
            kill_tree(run)
    assert run.returncode == 1
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1] == (
        f"cloudbake: error: lost the connection to the Dask scheduler at {cluster['address']}; "
        "it was not back within 2 s")
    summary = read_summary(out)
    assert summary["error"] and summary["totals"]["baked"] >= 1
    for record in summary["assets"]:
        if record["status"] == "baked":
            assert (out / record["name"] / "report.json").is_file()
        else:
            assert record["cause"] == "scheduler-lost"
            assert record["error"] == f"scheduler lost: {summary['error']}"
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
    assert summary["assets"][0]["error"] == f"not baked: {summary['error']}"
    assert summary["assets"][0]["cause"] == "no-cluster"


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
    out = tmp_path / "out"
    for name in ("c1", "c2", "c3"):  # one process ran all three: each log has its own lines
        log = (out / "logs" / f"{name}.log").read_text()
        assert log.count("attempt ") == 1 and log.count(" baked ") == 1
        assert f"into {out / name} in" in log
        assert all(str(out / other) not in log for other in {"c1", "c2", "c3"} - {name})
