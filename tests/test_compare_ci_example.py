"""examples/ci/bake_and_compare.sh, run against a stand-in `cloudbake` (the CLI lands later).

The stand-in's `bake` copies a prepared bake folder named in the input file; its `compare` is
the library (compare_paths, format_table) with the exit codes the CLI will have.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.compare_builders import make_bake, write_png

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "examples" / "ci" / "bake_and_compare.sh"

STAND_IN = f"""\
#!{sys.executable}
import shutil, sys
from pathlib import Path
from cloudbake.compare import compare_paths, format_table
from cloudbake.errors import CloudbakeError
args = sys.argv[1:]
if args[0] == "bake":
    shutil.copytree(Path(args[1]).read_text().strip(), args[args.index("-o") + 1])
elif args[0] == "compare":
    diff = args[args.index("--diff") + 1] if "--diff" in args else None
    try:
        verdict = compare_paths(args[1], args[2], diff_dir=diff)
    except CloudbakeError as exc:
        print(exc, file=sys.stderr)
        sys.exit(1)
    print(format_table(verdict))
    sys.exit(0 if verdict.passed else 1)
else:
    sys.exit(2)
"""


@pytest.fixture
def project(tmp_path):
    """A studio repo: clouds/{a,b}.usda (stand-ins), golden/{a,b}/ matching their bakes."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "cloudbake").write_text(STAND_IN, encoding="utf-8")
    (bin_dir / "cloudbake").chmod(0o755)
    (tmp_path / "clouds").mkdir()
    for seed, asset in enumerate(("a", "b")):
        prepared = make_bake(tmp_path / "prepared" / asset, clouds=("cumulus",), seed=seed)
        (tmp_path / "clouds" / f"{asset}.usda").write_text(str(prepared), encoding="utf-8")
        shutil.copytree(prepared, tmp_path / "golden" / asset)
    return tmp_path


def run(project: Path, **env: str) -> subprocess.CompletedProcess:
    environment = dict(os.environ, **env)
    environment["PATH"] = f"{project / 'bin'}{os.pathsep}{environment['PATH']}"
    environment["PYTHONPATH"] = str(REPO)
    return subprocess.run(
        ["bash", str(SCRIPT)], cwd=project, env=environment, capture_output=True, text=True,
        timeout=120,
    )


@pytest.mark.slow  # the CI script under bash, with a stand-in `cloudbake` process
def test_matching_bakes_pass(project):
    result = run(project)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "PASS: 2 assets match golden" in result.stdout


@pytest.mark.slow  # the CI script under bash, with a stand-in `cloudbake` process
def test_changed_bake_fails_and_leaves_diff_images(project):
    write_png(project / "prepared" / "b" / "cumulus" / "atlas.png",
              np.full((24, 24, 4), 255, np.uint8))
    result = run(project)
    assert result.returncode == 1
    assert "FAIL: b: differs from golden/b" in result.stdout
    diffs = sorted(p.name for p in (project / "cloudbake-ci" / "diffs").rglob("*.png"))
    assert diffs == ["atlas_png-alpha-diff.png", "atlas_png-diff.png"]
    table = (project / "cloudbake-ci" / "compare" / "b.txt").read_text(encoding="utf-8")
    assert "cumulus/atlas.png" in table and table.splitlines()[-1].startswith("FAIL")


@pytest.mark.slow  # the CI script under bash, with a stand-in `cloudbake` process
def test_missing_golden_fails(project):
    shutil.rmtree(project / "golden" / "a")
    result = run(project)
    assert result.returncode == 1
    assert "a: differs from golden/a" in result.stdout
    assert "REF bake directory missing" in result.stdout


@pytest.mark.slow  # the CI script under bash, with a stand-in `cloudbake` process
def test_golden_without_input_fails(project):
    (project / "clouds" / "b.usda").unlink()
    result = run(project)
    assert result.returncode == 1
    assert "b: golden without an input" in result.stdout


@pytest.mark.slow  # the CI script under bash, with a stand-in `cloudbake` process
def test_update_switch_rewrites_goldens(project):
    (project / "clouds" / "c.usda").write_text(str(project / "prepared" / "a"), encoding="utf-8")
    assert run(project).returncode == 1  # c has no golden yet
    result = run(project, CLOUDBAKE_UPDATE_GOLDENS="1")
    assert result.returncode == 0, result.stdout + result.stderr
    assert (project / "golden" / "c" / "cumulus" / "atlas.json").is_file()
    assert not (project / "golden" / "c" / "report.json").exists()
    assert run(project).returncode == 0


def test_workflow_runs_the_script_and_keeps_the_diffs():
    workflow = (REPO / "examples" / "ci" / "cloudbake-goldens.yml").read_text(encoding="utf-8")
    assert "ci/bake_and_compare.sh" in workflow
    assert "actions/upload-artifact" in workflow and "cloudbake-ci/diffs" in workflow


def _real_project(tmp_path: Path) -> Path:
    (tmp_path / "clouds").mkdir()
    shutil.copy(REPO / "examples" / "cumulus.usda", tmp_path / "clouds" / "cumulus.usda")
    return tmp_path


def _run_real(project: Path, **env: str) -> subprocess.CompletedProcess:
    environment = dict(os.environ, **env)
    environment["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{environment['PATH']}"
    return subprocess.run(["bash", str(SCRIPT)], cwd=project, env=environment,
                          capture_output=True, text=True, timeout=600)


@pytest.mark.slow  # whole `cloudbake` processes under bash
def test_the_real_cli_makes_goldens_of_kib_that_then_pass(tmp_path):
    project = _real_project(tmp_path)
    update = _run_real(project, CLOUDBAKE_UPDATE_GOLDENS="1")
    assert update.returncode == 0, update.stderr
    files = sorted(p for p in (project / "golden").rglob("*") if p.is_file())
    assert {p.name for p in files} == {"atlas.json", "atlas.png", "atlas.exr", "preview.png",
                                       "depth.exr", "depth.png"}
    assert sum(p.stat().st_size for p in files) < 350 * 1024  # the README says about 290 KiB
    check = _run_real(project)
    assert check.returncode == 0, check.stdout + check.stderr


@pytest.mark.slow  # whole `cloudbake` processes under bash
def test_bake_options_pass_through(tmp_path):
    project = _real_project(tmp_path)
    result = _run_real(project, CLOUDBAKE_UPDATE_GOLDENS="1",
                       CLOUDBAKE_BAKE_OPTIONS="--frames 3 --tile 32 --format png")
    assert result.returncode == 0, result.stderr
    manifest = json.loads((project / "golden" / "cumulus" / "cumulus" / "atlas.json")
                          .read_text(encoding="utf-8"))
    assert manifest["cloudbake"]["layout"]["cols"] == 3
    assert manifest["cloudbake"]["tile"]["cell"] == 32
    assert not (project / "golden" / "cumulus" / "cumulus" / "atlas.exr").exists()


def test_the_ci_example_cites_only_files_in_the_checkout():
    import re

    for doc in (REPO / "examples" / "ci").iterdir():
        text = doc.read_text(encoding="utf-8")
        for cited in re.findall(r"\b((?:spec|schemas|examples|docs)/[\w./-]+\.\w+)", text):
            assert (REPO / cited).exists(), f"{doc.name} cites {cited}, not in the checkout"
