"""SIGINT and SIGTERM as an exception, so every staged output is cleaned up on the way out.

Python's default SIGTERM kills the process where it stands (no `finally` runs), which left
killed bakes' staging folders behind; raised as `Interrupted`, the signal unwinds through
output.staged_directory like any failure. The CLI turns it into exit 128 + signal number.

The signals never interrupt native code: every thread blocks them and one watcher thread
takes them with sigwait and hands them to the main thread (Mesa's shader compiler crashed
when a signal landed in it). Within `held()` (the swap of an old output for the new one) a
signal waits until the block is done.
"""

from __future__ import annotations

import _thread
import contextlib
import signal
import threading
from collections.abc import Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)
_state = {"held": 0, "pending": None, "raised": False, "exit_at_once": False}


class Interrupted(BaseException):
    """A signal asked the run to stop. BaseException, so no `except Exception` swallows it."""

    def __init__(self, signum: int):
        self.signum = signum
        self.exit_code = 128 + signum
        super().__init__(signal.Signals(signum).name)


def _handler(signum, _frame):
    if _state["raised"]:  # a second signal during the clean-up: let the clean-up finish
        return
    if _state["held"]:
        _state["pending"] = signum
        return
    _state["raised"] = True
    raise Interrupted(signum)


def interrupted() -> bool:
    """Whether a signal has been raised as Interrupted in this process."""
    return bool(_state["raised"])


def exit_at_once_if_interrupted() -> None:
    """Called by what holds native state that tearing the interpreter down after a signal
    could crash on (a GL context cut short mid-render): the program then ends with os._exit
    once the signal has unwound. Without it the program exits normally, so exit handlers
    run (multiprocessing's release the semaphores of bake-many's worker queues)."""
    _state["exit_at_once"] = True


def exits_at_once() -> bool:
    """Whether an interrupted program should end with os._exit (see above)."""
    return bool(_state["raised"] and _state["exit_at_once"])


@contextlib.contextmanager
def held() -> Iterator[None]:
    """A signal arriving within the block is raised when the block is done."""
    _state["held"] += 1
    try:
        yield
    finally:
        _state["held"] -= 1
    if not _state["held"] and _state["pending"] is not None:
        signum, _state["pending"] = _state["pending"], None
        _handler(signum, None)


def _watch(stop: threading.Event, signals: tuple[int, ...]) -> None:
    while True:
        signum = signal.sigwait(signals)
        if stop.is_set():
            return
        _thread.interrupt_main(signum)


@contextlib.contextmanager
def signals_raise() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise Interrupted in the main thread (once)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    # A signal the caller ignores (nohup, a background job's SIGINT) stays ignored.
    signals = tuple(s for s in SIGNALS if signal.getsignal(s) is not signal.SIG_IGN)
    if not signals:
        yield
        return
    previous = {s: signal.signal(s, _handler) for s in signals}
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, signals)  # threads made later inherit it
    stop = threading.Event()
    watcher = threading.Thread(target=_watch, args=(stop, signals), name="cloudbake-signals",
                               daemon=True)
    watcher.start()
    _state.update(raised=False, pending=None)
    try:
        yield
    finally:
        stop.set()
        signal.pthread_kill(watcher.ident, signals[0])  # wakes sigwait; it sees `stop`
        watcher.join()
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        for s, old in previous.items():
            signal.signal(s, old)
