"""What a bake says on stderr: nothing by default off a terminal, a progress bar on one, one
line per stage with its time at -v, what was chosen and why at -vv."""

from __future__ import annotations

import os
import pty
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

ROOT = Path(__file__).resolve().parent.parent
CUMULUS = ROOT / "examples" / "cumulus.usda"
SMALL = ["--frames", "2", "--tile", "32"]
SECONDS = r"\d+\.\d\d s"


def bake(tmp_path: Path, *flags: str):
    return CliRunner().invoke(cli, ["bake", str(CUMULUS), "-o", str(tmp_path / "o"), *SMALL,
                                    *flags])


def test_default_stderr_is_quiet_off_a_terminal(tmp_path):
    result = bake(tmp_path)
    assert result.exit_code == 0 and result.stderr == ""


def test_v_gives_one_line_per_stage_with_its_time(tmp_path):
    lines = bake(tmp_path, "-v").stderr.splitlines()
    for stage in ("read and plan", "cumulus: light pass", "cumulus: frames", "cumulus: files",
                  "total"):
        assert any(re.fullmatch(f"cloudbake: {stage}: {SECONDS}", line) for line in lines), stage


def test_shade_v_gives_its_stages(tmp_path):
    result = CliRunner().invoke(cli, ["shade", str(CUMULUS), "-o", str(tmp_path / "s.usda"),
                                      "-v"])
    lines = result.stderr.splitlines()
    for stage in ("read", "cumulus: light pass", "write"):
        assert any(re.fullmatch(f"cloudbake: {stage}: {SECONDS}", line) for line in lines), stage


def test_vv_says_what_was_chosen_and_why(tmp_path):
    text = bake(tmp_path, "-vv").stderr
    assert "/World/cumulus: hemi-octahedral 2×2 frames (grid given by --frames" in text
    assert "tile 32 px (tile given by --tile" in text
    assert re.search(r"/World/cumulus: exposure [0-9.]+ \(auto\)", text)
    assert bake(tmp_path / "q", "-q").stderr == ""


def _on_a_terminal(*args: str) -> tuple[int, str]:
    """Run `cloudbake ARGS` with stderr on a pseudo-terminal; its exit code and stderr."""
    leader, follower = pty.openpty()
    environment = dict(os.environ, PYTHONPATH=str(ROOT))
    process = subprocess.Popen([sys.executable, "-m", "cloudbake.cli.main", *args], cwd=ROOT,
                               env=environment, stdout=subprocess.DEVNULL, stderr=follower)
    os.close(follower)
    chunks = []
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(leader)
    return process.wait(timeout=300), b"".join(chunks).decode("utf-8", "replace")


@pytest.mark.slow  # a whole CLI process on a pseudo-terminal
@pytest.mark.parametrize(("command", "label"), [("bake", "baking"), ("shade", "light pass"),
                                              ("generate", "generating")])
def test_a_progress_bar_on_a_terminal(tmp_path, command, label):
    out = tmp_path / ("o" if command == "bake" else "o.usda")
    source = "cumulus" if command == "generate" else str(CUMULUS)
    code, stderr = _on_a_terminal(command, source, "-o", str(out),
                                  *(SMALL if command == "bake" else []))
    assert code == 0, stderr
    assert label in stderr and "100%" in stderr, stderr


@pytest.mark.slow  # a whole CLI process on a pseudo-terminal
def test_compare_shows_a_progress_bar_on_a_terminal(tmp_path):
    out = tmp_path / "o"
    assert bake(tmp_path, "-q").exit_code == 0
    code, stderr = _on_a_terminal("compare", str(out), str(out))
    assert code == 0 and "comparing" in stderr and "100%" in stderr, stderr


@pytest.mark.slow  # a whole CLI process on a pseudo-terminal
def test_bench_shows_a_progress_bar_on_a_terminal():
    code, stderr = _on_a_terminal("bench", "--light-pass", "--counts", "200")
    assert code == 0 and "benchmarks" in stderr and "100%" in stderr, stderr
