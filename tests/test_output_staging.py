"""Staging leftovers of killed runs are removed by the next run into the same place, and only
when their owner is gone; a live run's staging is never touched."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from cloudbake.output import remove_stale_staging, staged_directory, staged_file


def _start_ticks(pid: int) -> str:
    """Field 22 of /proc/<pid>/stat, read here independently of output.py."""
    text = Path(f"/proc/{pid}/stat").read_text()
    return text[text.rindex(")") + 2:].split()[19]


def _boot() -> str:
    return Path("/proc/sys/kernel/random/boot_id").read_text().strip().replace("-", "")[:12]


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def _leftover(parent: Path, target: str, pid: int, start: str, end: str = ".partial") -> Path:
    path = parent / f".{target}.cloudbake-{pid}-{start}-{_boot()}-abc123{end}"
    path.mkdir()
    (path / "atlas.png").write_bytes(b"half written")
    return path


def test_a_killed_runs_staging_is_removed_and_a_live_ones_kept(tmp_path):
    dead = _leftover(tmp_path, "out", _dead_pid(), "12345")
    reused = _leftover(tmp_path, "out", os.getpid(), "1")  # our pid, another start time
    live = _leftover(tmp_path, "out", os.getpid(), _start_ticks(os.getpid()))
    other = _leftover(tmp_path, "other", _dead_pid(), "1")  # another output's: not ours to judge
    foreign = tmp_path / ".out.abc.partial"  # no owner recorded (an older cloudbake): kept
    foreign.mkdir()
    with staged_directory(tmp_path / "out") as staging:
        (staging / "a.txt").write_text("a")
    assert not dead.exists() and not reused.exists()
    assert live.is_dir() and other.is_dir() and foreign.is_dir()
    assert (tmp_path / "out" / "a.txt").read_text() == "a"


def test_staged_file_removes_stale_files_too(tmp_path):
    stale = tmp_path / f".layer.usda.cloudbake-{_dead_pid()}-7-{_boot()}-xyz.usda"
    stale.write_text("half")
    with staged_file(tmp_path / "layer.usda") as staging:
        staging.write_text("#usda 1.0\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["layer.usda"]


def test_a_killed_swap_puts_the_previous_output_back(tmp_path):
    """Killed between moving the old output aside and renaming the new one in: the old one
    comes back rather than being deleted."""
    old = _leftover(tmp_path, "out", _dead_pid(), "99", end=".old")
    removed = remove_stale_staging(tmp_path / "out")
    assert removed == [old]
    assert (tmp_path / "out" / "atlas.png").read_bytes() == b"half written"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_another_boot_means_the_owner_is_gone(tmp_path):
    path = tmp_path / f".out.cloudbake-{os.getpid()}-{_start_ticks(os.getpid())}-000000000000-q"
    path.mkdir()
    assert remove_stale_staging(tmp_path / "out") == [path]
    assert not path.exists()


def test_staging_names_carry_their_owner(tmp_path):
    with staged_directory(tmp_path / "out") as staging:
        token = f"{os.getpid()}-{_start_ticks(os.getpid())}-{_boot()}-"
        assert staging.name.startswith(f".out.cloudbake-{token}"), staging.name
        assert staging.parent == tmp_path


def test_a_zombie_owner_counts_as_gone(tmp_path):
    """A killed run whose process was never reaped (a zombie) owns nothing any more."""
    import time

    child = subprocess.Popen(["true"])  # not waited for: once it exits it is a zombie
    deadline = time.monotonic() + 30
    stat = Path(f"/proc/{child.pid}/stat")
    while stat.read_text().rsplit(")", 1)[1].split()[0] != "Z":
        assert time.monotonic() < deadline, "the child never exited"
        time.sleep(0.01)
    try:
        zombie = _leftover(tmp_path, "out", child.pid, _start_ticks(child.pid))
        with staged_directory(tmp_path / "out") as staging:
            (staging / "a.txt").write_text("a")
        assert not zombie.exists()
    finally:
        child.wait()
