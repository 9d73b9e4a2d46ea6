"""Progress on stderr for long work, shown only to a person watching a terminal."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable

import click

#: Called as progress(advance) with the number of steps just finished.
Progress = Callable[[int], None]


def no_progress(_steps: int) -> None:
    return None


class ProgressBar:
    """A click progress bar on stderr, or nothing when stderr is not a terminal."""

    def __init__(self, total: int, label: str, enabled: bool = True):
        self._bar = None
        if enabled and sys.stderr.isatty() and total > 0:
            self._bar = click.progressbar(length=total, label=label, file=sys.stderr)
            self._bar.__enter__()

    def __call__(self, steps: int) -> None:
        if self._bar is not None:
            self._bar.update(steps)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
            self._bar = None


class StageLog(dict):
    """Stage name → seconds, logged as each is recorded: `-v` shows one line per stage with
    its time as the bake goes (the same figures --timings records)."""

    def __init__(self, logger: logging.Logger):
        super().__init__()
        self._log = logger

    def __setitem__(self, stage: str, seconds: float) -> None:
        super().__setitem__(stage, seconds)
        where, _, what = stage.rpartition(".")  # "<cloud>.light_pass" or "total"
        self._log.info("%s%s: %.2f s", f"{where}: " if where else "", what.replace("_", " "),
                       seconds)
