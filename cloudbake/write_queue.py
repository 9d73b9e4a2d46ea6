"""Output files written on worker threads while the next work proceeds.

The GL work stays on the calling thread; the encoders (numpy, OpenImageIO with OpenEXR and
libpng/zlib) release the GIL, so a cloud's EXR, PNG and preview encode side by side, and
beside the frames of the next cloud. Every file is made by one job from values fixed when the
job was submitted, so the bytes never depend on which thread ran when. Results come back in
submission order; the first failure (in submission order) is raised only once every job has
stopped, so a staging folder is removed only when nothing is writing into it any more.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import FIRST_EXCEPTION, Future, ThreadPoolExecutor, wait
from typing import Any

#: Enough threads to keep both of a small machine's cores busy with encoding while the GL
#: thread renders; more only add memory (each job holds its images until written).
MAX_WRITERS = 4


def default_writers() -> int:
    return max(2, min(MAX_WRITERS, os.cpu_count() or 1))


def _failed(job: Future) -> bool:
    return job.done() and not job.cancelled() and job.exception() is not None


class WriteQueue:
    """Ordered writer jobs over a thread pool; a context manager that waits for all of them.

    Leaving the block normally waits for every job and raises the first failure; leaving it by
    an exception cancels the jobs not yet started and waits for those running before the
    exception goes on.
    """

    def __init__(self, workers: int | None = None):
        self._pool = ThreadPoolExecutor(max_workers=workers or default_writers(),
                                        thread_name_prefix="cloudbake-write")
        self._jobs: list[Future] = []

    def submit(self, write: Callable[..., Any], *args: Any, **kwargs: Any) -> Future:
        """Run write(*args, **kwargs) on a writer thread; its future."""
        job = self._pool.submit(write, *args, **kwargs)
        self._jobs.append(job)
        return job

    def wait(self, jobs: list[Future] | None = None) -> list[Any]:
        """Wait for `jobs` (default: every job so far); their results in submission order.

        A failure is raised only after all of `jobs` have stopped, the earliest submitted
        first; once one has failed, the jobs not yet started are cancelled.
        """
        chosen = list(self._jobs if jobs is None else jobs)
        wait(chosen, return_when=FIRST_EXCEPTION)
        if any(_failed(job) for job in chosen):
            self._cancel()  # what has not started never will
            wait(self._jobs)  # and what is running finishes before the error goes on
            raise next(job for job in chosen if _failed(job)).exception()
        return [job.result() for job in chosen]

    def _cancel(self) -> None:
        for job in self._jobs:
            job.cancel()

    def close(self, failed: bool) -> None:
        """Stop: on failure cancel what has not started; always wait for what is running."""
        if failed:
            self._cancel()
        self._pool.shutdown(wait=True, cancel_futures=failed)

    def __enter__(self) -> WriteQueue:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None:
            self.close(failed=True)
            return
        try:
            self.wait()
        except BaseException:
            self.close(failed=True)
            raise
        self.close(failed=False)
