"""Each asset's own log while bakes run side by side in one process (cloudbake/many/tasklog.py):
threads log interleaved, every line lands in its own bake's log, and the shared `cloudbake`
logger is set up once, not on every try."""

from __future__ import annotations

import logging
import threading

import pytest

from cloudbake.many.tasklog import asset_log

log = logging.getLogger("cloudbake")


def _bake(path, name: str, lines: int, barrier: threading.Barrier) -> None:
    with asset_log(path, f"attempt 1 of {name}", on_worker=False):
        for number in range(lines):
            barrier.wait()  # both threads log each line at the same moment
            log.warning("%s line %d", name, number)


@pytest.fixture
def warnings_shown():
    """The logger as a command leaves it (level WARNING), put back afterwards."""
    level = log.level
    log.setLevel(logging.WARNING)
    yield
    log.setLevel(level)


def test_bakes_side_by_side_keep_their_own_lines(tmp_path, warnings_shown):
    handlers_before = list(log.handlers)
    level_before = log.level
    barrier = threading.Barrier(2)
    paths = {name: tmp_path / f"{name}.log" for name in ("a", "b")}
    threads = [threading.Thread(target=_bake, args=(paths[n], n, 20, barrier)) for n in paths]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for name, path in paths.items():
        lines = path.read_text().splitlines()
        assert lines[0] == f"attempt 1 of {name}"
        assert lines[1:] == [f"WARNING {name} line {n}" for n in range(20)]
    for _ in range(5):  # more tries: the logger is not set up again
        with asset_log(tmp_path / "c.log", "attempt", on_worker=False):
            pass
    added = [h for h in log.handlers if h not in handlers_before]
    assert len(added) <= 1 and log.level == level_before  # once per process, levels kept
    log.handlers.clear()  # as a command's logging set-up does
    with asset_log(tmp_path / "d.log", "attempt 1 of d", on_worker=False):
        log.warning("d after the clear")
    assert (tmp_path / "d.log").read_text().splitlines()[1] == "WARNING d after the clear"
    log.warning("outside any bake")  # goes to no asset's log
    assert "outside" not in "".join(p.read_text() for p in paths.values())
