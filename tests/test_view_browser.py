"""Finding Chromium for the headless page: $CLOUDBAKE_CHROMIUM, then PATH, else the fix named.

(Driving the page itself needs Chromium: tests/test_view_page.py and the others marked slow.)
"""

from __future__ import annotations

import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.view.browser import chromium_path


def _executable(folder, name: str = "chromium"):
    path = folder / name
    path.write_text("#!/bin/sh\n")
    path.chmod(0o755)
    return path


def test_the_environment_variable_wins_over_path(tmp_path, monkeypatch):
    chosen = _executable(tmp_path, "my-chromium")
    (tmp_path / "bin").mkdir()
    _executable(tmp_path / "bin")
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    monkeypatch.setenv("CLOUDBAKE_CHROMIUM", str(chosen))
    assert chromium_path() == str(chosen)
    monkeypatch.delenv("CLOUDBAKE_CHROMIUM")
    assert chromium_path() == str(tmp_path / "bin" / "chromium")


def test_no_chromium_names_the_fix(tmp_path, monkeypatch):
    monkeypatch.delenv("CLOUDBAKE_CHROMIUM", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(CloudbakeError, match=r"apt-get install chromium.*CLOUDBAKE_CHROMIUM"):
        chromium_path()


def test_a_file_that_cannot_run_is_not_chromium(tmp_path, monkeypatch):
    plain = tmp_path / "chromium"
    plain.write_text("not a program")
    plain.chmod(0o644)
    monkeypatch.setenv("CLOUDBAKE_CHROMIUM", str(plain))
    with pytest.raises(CloudbakeError, match="Chromium not found"):
        chromium_path()
