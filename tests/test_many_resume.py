"""A bake-many run SIGKILLed halfway (its whole process tree), then run again: the rerun bakes
only what is missing, every output is what `cloudbake bake` writes, no staging is left."""

from __future__ import annotations

import os
import signal
import subprocess

import psutil
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from tests.many_support import (
    BIN,
    folder_bytes,
    kill_tree,
    make_assets,
    read_summary,
    staging_left,
    statuses,
    wait_for,
)

# slow: a whole bake-many process tree
pytestmark = pytest.mark.slow

pytest.importorskip("distributed", reason="bake-many needs the 'many' extra (Dask distributed)")
pytestmark = pytest.mark.slow  # Dask clusters and whole CLI processes

OPTIONS = ["--frames", "4", "--tile", "64"]
TRIES = 20


def _finished(out) -> list[str]:
    return sorted(p.name for p in out.glob("c*") if (p / "report.json").is_file())


def _freeze_halfway(run: subprocess.Popen, out) -> None:
    """SIGSTOP the run's whole group at a moment when a bake has finished and another is
    staged. A small bake can finish between one look at the folder and the kill, so the
    group is stopped first and looked at again; when the staged bake got through in between,
    it goes on and the wait starts over."""
    for _ in range(TRIES):
        wait_for(lambda: _finished(out) and staging_left(out), "a finished and a staged bake")
        os.killpg(run.pid, signal.SIGSTOP)
        if _finished(out) and staging_left(out) and len(_finished(out)) < 6:
            return
        os.killpg(run.pid, signal.SIGCONT)
    raise AssertionError(f"no moment with a finished and a staged bake in {TRIES} tries")


@pytest.fixture(scope="module")
def killed_then_rerun(tmp_path_factory):
    root = tmp_path_factory.mktemp("resume")
    stages = make_assets(root / "in", 6, particles=3000)
    out = root / "out"
    run = subprocess.Popen([str(BIN / "cloudbake"), "bake-many", str(root / "in"), "-o", str(out),
                            "--workers", "2", "-q", *OPTIONS],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           start_new_session=True)
    try:  # kill once some bakes are done and others are being written
        _freeze_halfway(run, out)
        tree = [run.pid] + [p.pid for p in psutil.Process(run.pid).children(recursive=True)]
    finally:
        kill_tree(run)
    wait_for(lambda: not any(psutil.pid_exists(p) and psutil.Process(p).status() !=
                             psutil.STATUS_ZOMBIE for p in tree), "the killed tree to be gone")
    done_before = _finished(out)
    staged_before = staging_left(out)
    rerun = CliRunner().invoke(cli, ["bake-many", str(root / "in"), "-o", str(out), *OPTIONS])
    return {"root": root, "stages": stages, "out": out, "tree": tree, "done": done_before,
            "staged": staged_before, "rerun": rerun}


def test_the_kill_was_halfway(killed_then_rerun):
    assert len(killed_then_rerun["tree"]) >= 3  # the client and its two worker processes
    assert 1 <= len(killed_then_rerun["done"]) < 6
    assert killed_then_rerun["staged"]  # an unfinished bake's staging folder was left


def test_rerun_bakes_only_what_is_missing(killed_then_rerun, tmp_path):
    rerun, out = killed_then_rerun["rerun"], killed_then_rerun["out"]
    assert rerun.exit_code == 0, rerun.output
    expected = {f"c{i}": ("skipped" if f"c{i}" in killed_then_rerun["done"] else "baked")
                for i in range(1, 7)}
    assert statuses(read_summary(out)) == expected
    for stage in killed_then_rerun["stages"]:
        alone = tmp_path / stage.stem
        assert CliRunner().invoke(cli, ["bake", str(stage), "-o", str(alone), *OPTIONS]
                                  ).exit_code == 0
        assert folder_bytes(out / stage.stem) == folder_bytes(alone)


def test_rerun_leaves_no_stale_staging(killed_then_rerun):
    assert killed_then_rerun["rerun"].exit_code == 0
    assert staging_left(killed_then_rerun["out"]) == []



def test_a_skipped_assets_stale_staging_is_removed_too(tmp_path):
    """The killed run may have left staging beside an asset it (or an earlier run) finished:
    the rerun skips that asset, yet still removes the dead run's staging."""
    (stage,) = make_assets(tmp_path / "in", 1, particles=500)
    out = tmp_path / "out"
    run = ["bake-many", str(stage), "-o", str(out), "--workers", "1", "-q", *OPTIONS]
    assert CliRunner().invoke(cli, run).exit_code == 0
    child = subprocess.Popen(["true"])
    child.wait()  # a pid whose process is gone
    boot = open("/proc/sys/kernel/random/boot_id").read().strip().replace("-", "")[:12]
    stale = out / f".{stage.stem}.cloudbake-{child.pid}-12345-{boot}-abc123.partial"
    stale.mkdir()
    rerun = CliRunner().invoke(cli, run)
    assert rerun.exit_code == 0 and statuses(read_summary(out)) == {stage.stem: "skipped"}
    assert not stale.exists() and staging_left(out) == []
