"""`pytest --untouched`: the modules of cloudbake/ and cli/ that the selected tests never ran.

Meant for the fast loop (`python -m pytest -m "not slow" --untouched`): it fails the run, listing
them, when a module was not exercised. Exercised means one of the module's functions or methods
started while a test ran (setup, call or teardown; collection does not count); a module that
defines no function (a docstring, constants, re-exports) needs only to have been imported.

Recorded with a global trace function that declines every frame's line events, so it costs one
call per Python function call and no new dependency (sys.monitoring needs Python 3.12).
"""

from __future__ import annotations

import sys
import threading
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("cloudbake", "cli")
#: CPython's code flag of function bodies (module and class bodies lack it).
CO_OPTIMIZED = 0x1


def source_modules() -> dict[str, str]:
    """Every module file of the packages, by absolute path → dotted name as tests import it."""
    modules = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            if "node_modules" in path.parts or path == ROOT / "cli" / "__init__.py":
                continue  # cli/__init__.py is the wheel's: the checkout runs its stub instead
            parts = path.relative_to(ROOT).with_suffix("").parts
            parts = parts[:-1] if parts[-1] == "__init__" else parts
            dotted = ".".join(parts if package == "cloudbake" else ("cloudbake", *parts))
            modules[str(path)] = dotted
    return modules


def defines_functions(path: str) -> bool:
    """Whether the module's source holds a function or method body anywhere in it."""
    pending = [compile(Path(path).read_text(), path, "exec")]
    while pending:
        code = pending.pop()
        if code.co_flags & CO_OPTIMIZED:
            return True
        pending.extend(c for c in code.co_consts if isinstance(c, types.CodeType))
    return False


def _imported_from(dotted: str, path: str) -> bool:
    module = sys.modules.get(dotted)
    return module is not None and str(Path(getattr(module, "__file__", "") or "")) == path


class Touched:
    """A pytest plugin: traces function starts during the test loop, reports at the end."""

    def __init__(self) -> None:
        self.ran: set[str] = set()
        self.untouched: list[str] = []

    def _trace(self, frame, event, arg):
        code = frame.f_code
        if code.co_flags & CO_OPTIMIZED:
            self.ran.add(code.co_filename)
        # None: no line events for this frame, so the run stays near full speed.

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtestloop(self, session):
        threading.settrace(self._trace)
        sys.settrace(self._trace)
        try:
            yield
        finally:
            sys.settrace(None)
            threading.settrace(None)

    @pytest.hookimpl(tryfirst=True)
    def pytest_sessionfinish(self, session):
        if session.config.option.collectonly:
            return
        for path, dotted in source_modules().items():
            if path in self.ran:
                continue
            if defines_functions(path) or not _imported_from(dotted, path):
                self.untouched.append(dotted)
        if self.untouched and session.exitstatus == pytest.ExitCode.OK:
            session.exitstatus = pytest.ExitCode.TESTS_FAILED

    def pytest_terminal_summary(self, terminalreporter):
        write = terminalreporter.write_line
        if not self.untouched:
            write(f"--untouched: every module of {', '.join(PACKAGES)} was exercised")
            return
        terminalreporter.section(f"{len(self.untouched)} modules no selected test exercised")
        for dotted in self.untouched:
            write(dotted)
