"""Each asset's own log (OUTROOT/logs/<name>.log), also when one worker runs several bakes.

One handler is put on the shared `cloudbake` logger once per process, and the logger's level
set once; each bake marks its own context with its log file (a context variable), and the
handler writes a record to the log of the bake it was logged in. No try re-configures the
logger, so bakes running side by side in one worker (threads) never swap or lose lines.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from contextvars import ContextVar
from pathlib import Path

log = logging.getLogger("cloudbake")
#: The log file of the bake running in this context; None outside one.
_current: ContextVar[Path | None] = ContextVar("cloudbake_asset_log", default=None)


class _AssetLogHandler(logging.Handler):
    """Writes each record to the log file of the bake it was logged in (if any)."""

    def emit(self, record: logging.LogRecord) -> None:
        path = _current.get()
        if path is not None:
            append_line(path, self.format(record))

    def handleError(self, record: logging.LogRecord) -> None:  # noqa: N802 (logging's name)
        """A line that cannot be formatted is dropped: never a traceback on the worker."""


def append_line(path: Path, line: str) -> bool:
    """Append one line to a log; False when it cannot be written (a full disk: the record's
    error says so, the log cannot)."""
    try:
        with path.open("a", encoding="utf-8") as stream:
            stream.write(line + "\n")
        return True
    except OSError:
        return False


def _install(on_worker: bool) -> None:
    """Once per process (again only if someone cleared the logger's handlers): the handler;
    on a Dask worker also INFO lines recorded, and only in the asset logs (not also on the
    worker's stderr, the user's terminal)."""
    if any(isinstance(h, _AssetLogHandler) for h in log.handlers):
        return
    handler = _AssetLogHandler(logging.INFO)
    handler.setFormatter(logging.Formatter("%(levelname)s %(message)s"))
    log.addHandler(handler)
    if on_worker:  # a worker process is ours; elsewhere the caller's levels stand
        log.setLevel(logging.INFO)
        log.propagate = False


@contextlib.contextmanager
def asset_log(path: str | Path, header: str, on_worker: bool) -> Iterator[None]:
    """Within the block, this context's `cloudbake` lines go to the log at `path`, which
    gets `header` first (appended: the log tells every try of the run)."""
    _install(on_worker)
    append_line(Path(path), header)
    token = _current.set(Path(path))
    try:
        yield
    finally:
        _current.reset(token)
