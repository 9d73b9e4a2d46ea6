"""SIGINT and SIGTERM sent to a real `cloudbake bake` mid-bake: nothing is left behind, the
previous output is kept, and the exit codes are 130 and 143 (128 + the signal)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cloudbake import interrupt
from cloudbake.gl import shaders

ROOT = Path(__file__).resolve().parent.parent
CUMULUS = ROOT / "examples" / "cumulus.usda"


def _bake(out: Path, *options: str, ignore_sigint: bool = False) -> subprocess.Popen:
    environment = dict(os.environ, PYTHONPATH=str(ROOT))
    ignore = (lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)) if ignore_sigint else None
    return subprocess.Popen([sys.executable, "-m", "cloudbake.cli.main", "bake", str(CUMULUS), "-o",
                             str(out), *options], cwd=ROOT, env=environment,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=ignore)


def _staging(parent: Path) -> list[Path]:
    return [p for p in parent.iterdir() if p.name.startswith(".out.cloudbake-")]


def _wait_for_staging(process: subprocess.Popen, parent: Path) -> None:
    """Until the bake has made its staging folder (a wait, not a timed assertion)."""
    deadline = time.monotonic() + 120
    while not _staging(parent):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the bake never started writing"
        time.sleep(0.02)


@pytest.mark.slow  # a whole `cloudbake bake` process
@pytest.mark.parametrize(("signum", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)],
                         ids=["SIGTERM", "SIGINT"])
def test_a_signal_mid_bake_leaves_nothing_and_keeps_the_previous_output(tmp_path, signum,
                                                                         code):
    out = tmp_path / "out"
    first = _bake(out, "--frames", "2", "--tile", "32", "-q")
    assert first.wait() == 0, first.communicate()
    previous = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    # The default bake (16×16 frames of 256 px) runs for seconds: long enough to interrupt.
    process = _bake(out, "--overwrite", "-q")
    _wait_for_staging(process, tmp_path)
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == code, stderr
    assert "Traceback" not in stderr and "nothing half-written is left" in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging, no .old
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == previous


def test_a_signal_during_the_swap_waits_until_the_swap_is_done():
    from cloudbake.interrupt import Interrupted, _state, held, signals_raise

    finished = []
    with pytest.raises(Interrupted) as caught, signals_raise():
        with held():
            os.kill(os.getpid(), signal.SIGTERM)
            deadline = time.monotonic() + 60
            while _state["pending"] is None and time.monotonic() < deadline:
                time.sleep(0.01)  # the watcher thread hands the signal over
            finished.append("swap")
        finished.append("after")  # never reached: the signal is raised as the block ends
    assert finished == ["swap"] and caught.value.exit_code == 143
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL  # handlers restored


@pytest.mark.slow  # a whole `cloudbake bake` process
def test_an_ignored_sigint_stays_ignored(tmp_path):
    """A job started with SIGINT ignored (a shell's background job) is not stopped by it."""
    out = tmp_path / "out"
    process = _bake(out, "-q", "--frames", "8", ignore_sigint=True)
    _wait_for_staging(process, tmp_path)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stderr
    assert (out / "report.json").is_file()


class _SignalledDuringBuild:
    """Stands in for a moderngl context whose program build runs Python code while a signal
    arrives (what moderngl 5.13 does when it builds a program's members)."""

    def __init__(self):
        self.finished = False

    def _build(self, *_args, **_kwargs):
        os.kill(os.getpid(), signal.SIGINT)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:  # Python bytecode runs: where a raise would land
            time.sleep(0.01)
            if interrupt._state["pending"] is not None:
                break
        self.finished = True
        return "built"

    program = compute_shader = _build


@pytest.mark.parametrize("build", [shaders.build_program, shaders.build_compute_shader])
def test_a_signal_during_a_program_build_is_raised_after_it(build):
    ctx = _SignalledDuringBuild()
    with pytest.raises(interrupt.Interrupted), interrupt.signals_raise():
        build(ctx, **({"vertex_shader": "v"} if build is shaders.build_program
                      else {"source": "c"}))
        time.sleep(1)  # never reached whole: the held signal is raised as the build returns
    assert ctx.finished  # the build ran to its end; the signal came after it


def _signal_as_it_returns(make, signum=signal.SIGTERM):
    """`make`, then a signal that reaches the main thread before `make` has returned: the
    moment just after the mkdir of a staging folder, before anything could remove it."""

    def made_then_signalled(*args, **kwargs):
        made = make(*args, **kwargs)
        os.kill(os.getpid(), signum)
        deadline = time.monotonic() + 5
        while interrupt._state["pending"] is None and time.monotonic() < deadline:
            time.sleep(0.01)  # Python bytecode runs: an unheld signal is raised here
        return made

    return made_then_signalled


@pytest.mark.parametrize("staged", ["folder", "file"])
def test_a_signal_as_the_staging_is_made_leaves_nothing(tmp_path, monkeypatch, staged):
    """CI saw a SIGTERM'd bake leave its .partial folder once in dozens of runs: the signal
    landed between mkdtemp and the `try` that removes the folder."""
    import tempfile

    from cloudbake.output import staged_directory, staged_file

    name = "mkdtemp" if staged == "folder" else "mkstemp"
    monkeypatch.setattr(tempfile, name, _signal_as_it_returns(getattr(tempfile, name)))
    stage = staged_directory if staged == "folder" else staged_file
    out = tmp_path / "deeper" / ("out" if staged == "folder" else "out.usda")
    entered = []
    with pytest.raises(interrupt.Interrupted), interrupt.signals_raise():
        with stage(out) as staging:
            entered.append(staging)
    assert entered == []  # the held signal was raised before the block ran
    assert list(tmp_path.iterdir()) == []  # no staging and no parent folder made for it


def test_a_signal_during_the_swap_leaves_the_new_output_and_no_old_copy(tmp_path, monkeypatch):
    import tempfile

    from cloudbake.output import mark_as_ours, staged_directory

    out = tmp_path / "out"
    out.mkdir()
    mark_as_ours(out)
    (out / "file").write_text("old")
    with pytest.raises(interrupt.Interrupted), interrupt.signals_raise():
        with staged_directory(out, overwrite=True) as staging:
            mark_as_ours(staging)
            (staging / "file").write_text("new")
            # The swap's own mkdtemp (of the .old folder) is where the signal comes.
            monkeypatch.setattr(tempfile, "mkdtemp", _signal_as_it_returns(tempfile.mkdtemp))
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
    assert (out / "file").read_text() == "new"  # the swap, once begun, was finished
