"""What the client makes of an asset's tries (cloudbake/many/tries.py) and the typed records
(records.py), without Dask: each cause's line, mixed causes, the summary's record."""

from __future__ import annotations

from cloudbake.config import BakeOptions
from cloudbake.many.assets import Asset
from cloudbake.many.records import AssetRecord, Cause, Status
from cloudbake.many.summary import summary_document
from cloudbake.many.task import BakeJob, TryStart
from cloudbake.many.tries import AssetRun
from cloudbake.schemas import validation_errors


def _run(tries: int = 3) -> AssetRun:
    record = AssetRecord.of(Asset(name="a", input="in/a.usda"))
    job = BakeJob(name="a", input="in/a.usda", output="out/a", log="out/logs/a.log",
                  options=BakeOptions(), topic="t", tries=tries)
    return AssetRun(job=job, record=record)


def _start(run: AssetRun, pid: int, now: float = 0.0) -> None:
    run.started(TryStart("a", len(run.tries) + 1, f"tcp://w{pid}", pid), now)


def test_a_new_start_means_the_open_try_died_with_its_worker():
    run = _run()
    _start(run, 11)
    _start(run, 12)  # Dask re-ran the task: the first try's worker died
    assert [(t.pid, t.over, t.end) for t in run.tries] == [(11, True, Cause.WORKER_DIED),
                                                          (12, False, None)]
    assert run.current().pid == 12 and run.tries_left()
    _start(run, 13)
    run.close(Cause.WORKER_DIED)
    assert not run.tries_left()
    assert run.failure(set(), None) == (Cause.WORKER_DIED, "worker died 3 times")


def test_memory_kills_timeouts_and_crashes_are_named_and_counted():
    run = _run()
    _start(run, 21)
    _start(run, 22)  # 21 died: the nanny's memory event names its pid
    run.close(Cause.TIMED_OUT)
    _start(run, 23)
    run.close(Cause.CRASHED, "RuntimeError: GL context lost")
    cause, line = run.failure({21}, 600.0)
    assert cause is Cause.CRASHED  # the last try's
    assert line == ("out of memory (over the worker's memory limit) 1 time; timed out after "
                    "600 s 1 time; crashed 1 time: RuntimeError: GL context lost")


def test_an_asset_that_never_started_died_waiting():
    run = _run(tries=2)
    run.submissions = 2
    assert run.failure(set(), None) == (Cause.WORKER_DIED,
                                        "worker died 2 times before the bake started")


def test_records_are_typed_and_the_summary_is_valid():
    record = AssetRecord.of(Asset(name="a", input="in/a.usda"))
    assert (record.status, record.cause, record.log) == (None, None, "logs/a.log")
    failed = record.failed(Cause.DISK_FULL, "disk full:\n  No space left  on device",
                           attempts=1)
    assert failed.status is Status.FAILED and failed.error == "disk full: No space left on device"
    baked = AssetRecord.of(Asset(name="b", input="in/b.usda")).with_(
        status=Status.BAKED, key="ab" * 32, seconds=1.234567, attempts=1)
    summary = summary_document([baked, failed], "out", {"scheduler": "local", "workers": 1,
                               "retries": 2, "timeout": 3600.0}, 2.0, None)
    assert validation_errors(summary, "summary") == []
    assert summary["totals"] == {"assets": 2, "baked": 1, "skipped": 0, "failed": 1}
    assert [r["status"] for r in summary["assets"]] == ["failed", "baked"]  # by name
    assert summary["assets"][0]["cause"] == "disk-full"
    assert summary["assets"][1]["seconds"] == 1.2346
