"""The task's own pieces that need no worker (cloudbake/many/task.py): a full disk told from
other errors, outcomes as the events the client reads."""

from __future__ import annotations

import errno

import msgpack

from cloudbake.errors import CloudbakeError
from cloudbake.many.records import Cause, Status
from cloudbake.many.task import TryOutcome, _failure, disk_full


def _raised_from_none(cause: BaseException) -> CloudbakeError:
    try:
        try:
            raise cause
        except OSError:
            raise CloudbakeError("cannot write the output", file="out") from None
    except CloudbakeError as exc:
        return exc


def test_a_full_disk_is_found_by_errno_through_the_chain_or_by_the_systems_words():
    enospc = OSError(errno.ENOSPC, "No space left on device")
    assert disk_full(enospc) and disk_full(OSError(errno.EDQUOT, "Disk quota exceeded"))
    assert disk_full(_raised_from_none(enospc))  # `from None` keeps the context
    assert disk_full(RuntimeError("Error occurred writing file: No space left on device"))
    assert not disk_full(OSError(errno.EFBIG, "File too large"))  # a limit, not a full disk
    assert not disk_full(_raised_from_none(OSError(errno.EACCES, "Permission denied")))


def test_each_failure_has_its_cause():
    assert _failure(OSError(errno.ENOSPC, "No space left on device"))[0] is Cause.DISK_FULL
    assert _failure(CloudbakeError("not USD", file="a.usda")) == (
        Cause.BAD_INPUT, "bad input: a.usda: not USD")
    assert _failure(ValueError("boom\n  here")) == (Cause.CRASHED, "ValueError: boom here")


def test_an_outcome_goes_through_an_event_unchanged():
    outcome = TryOutcome(2, "tcp://w:1", Status.FAILED, Cause.DISK_FULL, "disk full: x", 1.5)
    event = msgpack.unpackb(msgpack.packb(outcome.event()))  # what the scheduler carries
    assert TryOutcome.of_event(event) == outcome
    baked = TryOutcome(1, "tcp://w:1", Status.BAKED, seconds=0.5)
    assert TryOutcome.of_event(msgpack.unpackb(msgpack.packb(baked.event()))) == baked
