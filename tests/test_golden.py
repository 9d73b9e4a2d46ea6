"""Golden bakes of the examples, checked by `cloudbake compare` itself (README, "Golden checks").

A missing golden fails. To rewrite them after an intended change, run
    CLOUDBAKE_UPDATE_GOLDENS=1 .venv/bin/python -m pytest tests/test_golden.py
and commit tests/golden/ (the test then fails once more, saying it rewrote them).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = Path(__file__).resolve().parent / "golden"
#: (golden name, input, options): small grids and tiles keep the goldens in KiB.
CASES = [
    ("cumulus", "examples/cumulus.usda", ["--frames", "4", "--tile", "64"]),
    ("two_lights", "examples/two_lights.usda",
     ["--frames", "3", "--tile", "64", "--phase", "henyey-greenstein", "--g", "0.6"]),
]
#: What a golden keeps: the files `compare` judges (it does not read report, glb or usda).
KEPT = {"atlas.json", "atlas.png", "atlas.exr", "preview.png", "depth.exr", "depth.png"}


def bake(tmp_path: Path, source: str, options: list[str]) -> Path:
    out = tmp_path / "bake"
    result = CliRunner().invoke(cli, ["bake", str(ROOT / source), "-o", str(out), "-q", *options])
    assert result.exit_code == 0, result.output
    return out


@pytest.mark.parametrize(("name", "source", "options"), CASES, ids=[c[0] for c in CASES])
def test_bake_matches_its_golden(tmp_path, name, source, options):
    out = bake(tmp_path, source, options)
    golden = GOLDEN / name
    if os.environ.get("CLOUDBAKE_UPDATE_GOLDENS") == "1":
        shutil.rmtree(golden, ignore_errors=True)
        for path in out.rglob("*"):
            if path.is_file() and path.name in KEPT:
                target = golden / path.relative_to(out)
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(path, target)
        pytest.fail(f"rewrote {golden}; commit it and run the tests again")
    assert golden.is_dir(), (
        f"golden {golden} is missing: set CLOUDBAKE_UPDATE_GOLDENS=1 to create it")
    result = CliRunner().invoke(cli, ["compare", str(golden), str(out),
                                      "--diff", str(tmp_path / "diff")])
    assert result.exit_code == 0, result.output


def test_a_real_change_fails_against_the_golden(tmp_path):
    name, source, options = CASES[0]
    out = bake(tmp_path, source, [*options, "--phase", "isotropic"])
    result = CliRunner().invoke(cli, ["compare", str(GOLDEN / name), str(out)])
    assert result.exit_code == 1, result.output
    assert "FAIL: 1 of 1 clouds failed" in result.output, result.output
    # The manifest names the change (the phase it records), as well as the images failing.
    assert 'model.phase: "rayleigh" in REF, "isotropic" in NEW' in result.output, result.output


def test_missing_golden_fails(tmp_path):
    name, source, options = CASES[0]
    out = bake(tmp_path, source, options)
    missing = tmp_path / "no-golden"
    result = CliRunner().invoke(cli, ["compare", str(missing), str(out)])
    assert result.exit_code == 1, result.output
    assert f"problem: REF bake directory missing: {missing}" in result.output, result.output
    assert "FAIL:" in result.output and "Traceback" not in result.output


def test_two_bakes_are_byte_identical(tmp_path):
    _, source, options = CASES[1]
    first = bake(tmp_path / "a", source, options) if (tmp_path / "a").mkdir() is None else None
    second = bake(tmp_path / "b", source, options) if (tmp_path / "b").mkdir() is None else None
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(second) for p in second.rglob("*") if p.is_file())
    assert {"report.json", "particles.usda"} <= {str(f) for f in files}
    for f in files:
        assert (first / f).read_bytes() == (second / f).read_bytes(), f
    for f in files:  # nothing that depends on where it ran
        data = (first / f).read_bytes()
        assert str(tmp_path).encode() not in data, f
