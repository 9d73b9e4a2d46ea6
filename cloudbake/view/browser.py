"""Headless Chromium driven by Playwright (PyPI), for screenshots, the tests and the benchmark.

Playwright drives the system's Chromium (Debian's `chromium`; tools/browser.sh installs it),
never a browser of its own. WebGL without a GPU runs on SwiftShader.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

from cloudbake.errors import CloudbakeError

CHROMIUM_FLAGS = ("--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                  "--ignore-gpu-blocklist")
#: How long the page may take to load a bake (seconds).
LOAD_TIMEOUT_S = 60.0


def chromium_path() -> str:
    """$CLOUDBAKE_CHROMIUM, or `chromium` on PATH; CloudbakeError naming the fix otherwise."""
    path = os.environ.get("CLOUDBAKE_CHROMIUM") or shutil.which("chromium")
    if not path or not os.access(path, os.X_OK):
        raise CloudbakeError("Chromium not found: install it (`apt-get install chromium`, or "
                             "`bash tools/browser.sh --test`) or set CLOUDBAKE_CHROMIUM")
    return path


def _playwright():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise CloudbakeError("headless use needs Playwright: pip install 'cloudbake[view]'"
                             ) from None
    return sync_playwright


@dataclass
class Page:
    """A loaded page and what it said on its console."""

    page: object
    version: str
    console: list[str] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)  # every URL the page asked for

    def state(self) -> dict:
        return self.page.evaluate("() => ({ state: window.cloudbake.state, "
                                  "error: window.cloudbake.error })")


@contextmanager
def browser_page(url: str, size: tuple[int, int] = (1280, 720), wait: bool = True,
                 extra_args: tuple[str, ...] = ()) -> Iterator[Page]:
    """Chromium on `url` at `size`; with `wait`, until the page is ready or has failed."""
    with _playwright()() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium_path(),
                                             args=[*CHROMIUM_FLAGS, *extra_args],
                                             headless=True)
        try:
            page = browser.new_page(viewport={"width": size[0], "height": size[1]})
            loaded = Page(page, browser.version)
            page.on("console", lambda m: (loaded.errors if m.type == "error"
                                          else loaded.console).append(m.text))
            page.on("pageerror", lambda e: loaded.errors.append(str(e)))
            page.on("request", lambda r: loaded.requests.append(r.url))
            page.goto(url)
            if wait:
                page.wait_for_function("() => window.cloudbake && window.cloudbake.state "
                                       "!== 'loading'", timeout=LOAD_TIMEOUT_S * 1000)
            yield loaded
        finally:
            browser.close()
