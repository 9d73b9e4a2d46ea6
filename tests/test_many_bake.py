"""bake-many on a real embedded LocalCluster: outputs byte-identical to `cloudbake bake`, the
summary and logs, skips, re-bakes, --force, a jobs file, bad input failing alone."""

from __future__ import annotations

import json
import os
import shutil

import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake import api
from cloudbake.schemas import validation_errors
from tests.many_support import (
    TINY,
    folder_bytes,
    make_assets,
    read_summary,
    staging_left,
    statuses,
)

# slow: Dask clusters
pytestmark = pytest.mark.slow

pytest.importorskip("distributed", reason="bake-many needs the 'many' extra (Dask distributed)")
pytestmark = pytest.mark.slow  # Dask clusters and whole CLI processes


def run(*args) -> object:
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def baked_alone(tmp_path, stage, *options) -> dict[str, bytes]:
    """What `cloudbake bake` writes for `stage` with `options`: the oracle."""
    out = tmp_path / "alone" / f"{stage.stem}-{abs(hash(options))}"
    result = run("bake", stage, "-o", out, *options)
    assert result.exit_code == 0, result.output
    return folder_bytes(out)


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    """Three tiny assets and one bad one in a folder, baked once by two workers."""
    root = tmp_path_factory.mktemp("many")
    lib = root / "lib"
    good = make_assets(lib, 3)
    (lib / "broken.usda").write_text("#usda 1.0\nthis is not USD\n")
    out = root / "out"
    result = run("bake-many", lib, "-o", out, "--workers", 2, "--json", *TINY)
    return {"root": root, "lib": lib, "good": good, "out": out, "result": result}


def test_each_asset_is_what_bake_writes_byte_for_byte(first_run, tmp_path):
    for stage in first_run["good"]:
        mine = folder_bytes(first_run["out"] / stage.stem)
        assert mine == baked_alone(tmp_path, stage, *TINY)
        assert "report.json" in mine and "particles.usda" in mine


def test_summary_and_logs_say_what_happened(first_run):
    result, out = first_run["result"], first_run["out"]
    assert result.exit_code == 1  # one asset failed
    summary = json.loads(result.stdout)  # --json: the summary is the one document on stdout
    assert summary == read_summary(out)
    assert validation_errors(summary, "summary") == []
    assert statuses(summary) == {"broken": "failed", "c1": "baked", "c2": "baked",
                                 "c3": "baked"}
    assert summary["totals"] == {"assets": 4, "baked": 3, "skipped": 0, "failed": 1}
    assert summary["engine"]["workers"] == 2 and summary["engine"]["retries"] == 2
    for record in summary["assets"]:
        log = (out / record["log"]).read_text()
        assert log.startswith("attempt 1 on worker ") and record["worker"] in log
        assert record["attempts"] == 1  # bad input too: it is final on the first try
    broken = next(r for r in summary["assets"] if r["name"] == "broken")
    assert "broken.usda" in broken["error"] and "\n" not in broken["error"]
    assert broken["cause"] == "bad-input" and broken["error"].startswith("bad input: ")
    assert broken["error"] in (out / "logs" / "broken.log").read_text()
    assert not (out / "broken").exists() and staging_left(out) == []


def test_rerun_with_nothing_to_do_touches_nothing(first_run):
    out, good = first_run["out"], first_run["good"]
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()
              and "logs" not in p.parts and p.name != "summary.json"}
    result = run("bake-many", *good, "-o", out, *TINY)
    assert result.exit_code == 0, result.output
    summary = read_summary(out)
    assert statuses(summary) == {"c1": "skipped", "c2": "skipped", "c3": "skipped"}
    assert all(r["attempts"] == 0 for r in summary["assets"])
    assert summary["engine"]["scheduler"] == "local"  # no cluster was even started
    assert before == {p: p.stat().st_mtime_ns for p in before}


def test_changed_input_or_options_rebake_only_that_asset(first_run, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(first_run["out"], out)
    c1, c2, c3 = (out.parent / "in" / s.name for s in first_run["good"])
    c1.parent.mkdir()
    for src in first_run["good"]:
        shutil.copy(src, out.parent / "in" / src.name)
    api.generate("cumulus", str(c2), seed=99, particles=200, overwrite=True)
    jobs = tmp_path / "jobs.toml"
    jobs.write_text(f'[[asset]]\ninput = "{c3}"\n[asset.bake]\ntile = 48\n')
    result = run("bake-many", c1, c2, "--jobs", jobs, "-o", out, *TINY)
    assert result.exit_code == 0, result.output
    assert statuses(read_summary(out)) == {"c1": "skipped", "c2": "baked", "c3": "baked"}
    assert folder_bytes(out / "c2") == baked_alone(tmp_path, c2, *TINY)
    # the asset's own option wins over the command line's
    assert folder_bytes(out / "c3") == baked_alone(tmp_path, c3, "--frames", "2", "--tile", "48")


def test_force_rebakes_everything_to_the_same_bytes(first_run, tmp_path):
    out = tmp_path / "out"
    good = first_run["good"][:2]
    first = run("bake-many", *good, "-o", out, *TINY)
    assert first.exit_code == 0, first.output
    before = {s.stem: folder_bytes(out / s.stem) for s in good}
    inode = os.stat(out / "c1" / "report.json").st_ino
    result = run("bake-many", *good, "-o", out, "--force", "-q", *TINY)
    assert result.exit_code == 0 and result.output == ""
    assert statuses(read_summary(out)) == {"c1": "baked", "c2": "baked"}
    assert {s.stem: folder_bytes(out / s.stem) for s in good} == before
    assert os.stat(out / "c1" / "report.json").st_ino != inode  # really written again


def test_config_file_applies_to_every_asset(first_run, tmp_path):
    config = tmp_path / "bake.toml"
    config.write_text('[bake]\nformat = ["png"]\n')
    out = tmp_path / "out"
    stage = first_run["good"][0]
    result = run("bake-many", stage, "-o", out, "--config", config, *TINY)
    assert result.exit_code == 0, result.output
    assert folder_bytes(out / "c1") == baked_alone(tmp_path, stage, "--config", str(config),
                                                   *TINY)
    assert not any(name.endswith(".exr") for name in folder_bytes(out / "c1"))


def test_missing_input_and_foreign_folder_fail_alone_without_a_cluster(first_run, tmp_path):
    out = tmp_path / "out"
    (out / "c1").mkdir(parents=True)
    (out / "c1" / "mine.txt").write_text("not a bake")
    result = run("bake-many", first_run["good"][0], tmp_path / "gone.usda", "-o", out, *TINY)
    assert result.exit_code == 1
    summary = read_summary(out)
    errors = {r["name"]: r["error"] for r in summary["assets"]}
    assert "gone.usda: input file not found" in errors["gone"]
    assert "not a cloudbake bake" in errors["c1"]
    assert (out / "c1" / "mine.txt").read_text() == "not a bake"  # left alone
    assert all(r["attempts"] == 0 for r in summary["assets"])
    assert errors["gone"] in (out / "logs" / "gone.log").read_text()


def test_usage_errors_exit_2():
    assert run("bake-many", "-o", "x").exit_code == 2  # no INPUT, no --jobs
    assert run("bake-many", "a.usda", "-o", "x", "--retries", "-1").exit_code == 2
    assert run("bake-many", "a.usda", "-o", "x", "--overwrite").exit_code == 2  # not copied
    assert run("bake-many", "a.usda", "-o", "x", "--workers", 2, "--scheduler",
               "tcp://127.0.0.1:1").exit_code == 2


def test_each_record_is_reported_as_it_is_known(first_run):
    from cloudbake.many import bake_many

    seen, total = [], []
    summary = bake_many([str(p) for p in first_run["good"]], first_run["out"],
                        overrides={"bake": {"frames": 2, "tile": 32}}, on_start=total.append,
                        on_record=seen.append)
    assert total == [3]
    assert [r.document() for r in sorted(seen, key=lambda r: r.name)] == summary["assets"]


def test_progress_bar_on_a_terminal_shows_the_counts(first_run):
    import subprocess
    import sys
    from pathlib import Path

    main, terminal = os.openpty()  # stderr is a terminal: the bar shows
    try:
        run = subprocess.run([str(Path(sys.executable).parent / "cloudbake"), "bake-many",
                              *map(str, first_run["good"]), "-o", str(first_run["out"]),
                              *TINY], stderr=terminal, stdout=subprocess.PIPE, timeout=120)
        os.close(terminal)
        shown = b""
        while chunk := _read(main):
            shown += chunk
    finally:
        os.close(main)
    assert run.returncode == 0
    assert b"bake-many" in shown and b"0 baked, 3 skipped, 0 failed" in shown


def _read(fd: int) -> bytes:
    try:
        return os.read(fd, 4096)
    except OSError:  # EIO: the terminal's other end is closed
        return b""
