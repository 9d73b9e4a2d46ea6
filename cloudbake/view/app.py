"""The two ways `cloudbake view` runs: serving a bake to a browser, or one headless view."""

from __future__ import annotations

import os
import sys
import tempfile
import webbrowser
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlencode, urlsplit

import numpy as np

from cloudbake.atlas.images import read_image, write_rgba8
from cloudbake.errors import CloudbakeError
from cloudbake.output import staged_file
from cloudbake.view.bake_folder import read_bake_folder
from cloudbake.view.browser import Page, browser_page
from cloudbake.view.server import routes, serving, sky_faces


def prepare(folder: str | Path, skybox: str | Path | None = None,
            sun: Sequence[float] | None = None, texture: str = "png") -> dict:
    """Every route of the page for `folder`, checked (CloudbakeError before any server); a
    `sun` (azimuth°, elevation°) needs a bake with six-way maps, which the page relights;
    `texture` is what the page draws from (view --texture: png, auto or a format)."""
    bake = read_bake_folder(folder, texture)
    if sun is not None and not bake.relightable():
        raise CloudbakeError("this bake has no six-way maps, so --sun has nothing to relight "
                             "(bake it with --maps six-way)", file=str(folder))
    return routes(bake, sky_faces(skybox))


@contextmanager
def served_page(table: dict, query: str = "", size: tuple[int, int] = (1280, 720), *,
                wait: bool = True, extra_args: tuple[str, ...] = ()) -> Iterator[Page]:
    """The page of `table` (prepare's routes) served on 127.0.0.1 and open in headless
    Chromium at `query` and `size`; the browser and the server are gone after the block."""
    with serving(table) as address, browser_page(address + query, size, wait=wait,
                                                 extra_args=extra_args) as page:
        yield page


def serve(folder: str | Path, *, port: int = 0, skybox: str | Path | None = None,
          open_browser: bool = True, echo: Callable[[str], None] = print,
          on_serving: Callable[[dict], None] | None = None,
          wait: Callable[[], None] | None = None, eye: Sequence[float] | None = None,
          target: Sequence[float] | None = None, fov: float | None = None,
          sun: Sequence[float] | None = None, texture: str = "png") -> None:
    """Serve the page for `folder` on 127.0.0.1 until interrupted (or until `wait` returns);
    `eye`, `target` and `fov` set the page's first view, `sun` its first sun, `texture` what
    it draws from. `on_serving` gets {folder, url, port} once the server is up (default: a
    line to `echo`)."""
    table = prepare(folder, skybox, sun, texture)
    with serving(table, port) as address:
        query = view_query(eye, target, fov, sun)
        url = address + (query if query != "?" else "")
        served = {"folder": str(folder), "url": url, "port": urlsplit(address).port}
        (on_serving or (lambda s: echo(f"cloudbake view: serving {s['folder']} at {s['url']} "
                                       "(Ctrl-C stops)")))(served)
        if open_browser and _has_display():
            webbrowser.open(url)
        elif open_browser:
            echo("cloudbake view: no display here; open the address in a browser")
        try:
            (wait or _forever)()
        except KeyboardInterrupt:
            pass


def _has_display() -> bool:
    """False on a Linux machine without X or Wayland, where Python's webbrowser would start a
    text-mode browser in this terminal."""
    return not sys.platform.startswith("linux") or bool(
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _forever() -> None:
    import threading

    never = threading.Event()
    while not never.wait(0.2):  # wakes, so a signal handed to this thread is raised here
        pass


def view_query(eye: Sequence[float] | None = None, target: Sequence[float] | None = None,
               fov: float | None = None, sun: Sequence[float] | None = None, **extra) -> str:
    """The page's URL parameters (main.js)."""
    params = {k: ",".join(repr(float(v)) for v in value)
              for k, value in (("eye", eye), ("target", target), ("sun", sun))
              if value is not None}
    if fov is not None:
        params["fov"] = repr(float(fov))
    params.update({k: str(v) for k, v in extra.items()})
    return "?" + urlencode(params, safe=",")


def screenshot(folder: str | Path, out: str | Path, *, eye: Sequence[float],
               target: Sequence[float], size: tuple[int, int] = (1280, 720), fov: float = 60.0,
               skybox: str | Path | None = None, overwrite: bool = False,
               sun: Sequence[float] | None = None, texture: str = "png") -> dict:
    """Render one view of `folder` in headless Chromium and write it to `out` (any format
    OpenImageIO writes; whole or not at all), under `sun` (azimuth°, elevation°) where the
    bake is six-way, drawn from `texture`; no server is left running."""
    table = prepare(folder, skybox, sun, texture)
    query = view_query(eye, target, fov, sun, still=1)
    with served_page(table, query, size) as page:
        state = page.state()
        if state["state"] != "ready":
            raise CloudbakeError(state["error"] or "the page did not load", file=str(folder))
        png = page.page.locator("#view").screenshot()
        version = page.version
        textures = page.page.evaluate("() => window.cloudbake.textures")
    with tempfile.TemporaryDirectory() as tmp:
        shot = Path(tmp) / "view.png"
        shot.write_bytes(png)
        pixels = read_image(shot)
    rgba = np.clip(np.rint(pixels * 255.0), 0, 255).astype(np.uint8)
    if rgba.shape[2] == 3:
        rgba = np.concatenate([rgba, np.full(rgba.shape[:2] + (1,), 255, np.uint8)], axis=2)
    with staged_file(out, overwrite=overwrite) as staging:
        write_rgba8(staging, rgba)
    return {"file": str(out), "size": list(size), "chromium": version, "textures": textures}
