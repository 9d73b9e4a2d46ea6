"""The local server of `cloudbake view`: the page, the pinned three.js, one bake, its sky.

Only what the page needs is served, from a fixed table of routes built before the server
starts: the static files, three.js's build, the bake's manifests and images, /scene.json and
/sky.rgba (the six skybox faces side by side, raw RGBA8, as cloudbake.sky lays them out).
"""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import numpy as np

from cloudbake import sky
from cloudbake.errors import CloudbakeError
from cloudbake.view.bake_folder import BakeFolder, scene_description

HERE = Path(__file__).resolve().parent
STATIC = HERE / "static"
#: `npm ci` in this folder (tools/browser.sh) puts the pinned three.js here.
THREE_BUILD = HERE / "node_modules" / "three" / "build"
THREE_FILES = ("three.module.js", "three.core.js")
#: three.js's EXR reader (for bakes without a PNG) and the inflate it imports; its KTX2 reader
#: (view --texture), what that imports and the Basis transcoder it starts; its DDS reader.
THREE_ADDONS = ("examples/jsm/loaders/EXRLoader.js", "examples/jsm/libs/fflate.module.js",
                "examples/jsm/loaders/KTX2Loader.js", "examples/jsm/utils/WorkerPool.js",
                "examples/jsm/libs/ktx-parse.module.js", "examples/jsm/libs/zstddec.module.js",
                "examples/jsm/math/ColorSpaces.js", "examples/jsm/libs/basis/basis_transcoder.js",
                "examples/jsm/libs/basis/basis_transcoder.wasm",
                "examples/jsm/loaders/DDSLoader.js")
_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
          ".glsl": "text/plain; charset=utf-8", ".css": "text/css; charset=utf-8",
          ".json": "application/json", ".png": "image/png", ".exr": "image/x-exr",
          ".rgba": "application/octet-stream", ".wasm": "application/wasm"}


def three_build() -> Path:
    """The folder of the pinned three.js; CloudbakeError naming the fix where it is missing."""
    missing = [f for f in THREE_FILES if not (THREE_BUILD / f).is_file()]
    missing += [f for f in THREE_ADDONS if not (THREE_BUILD.parent / f).is_file()]
    if missing:
        raise CloudbakeError(
            f"three.js is not installed ({', '.join(missing)} missing); run "
            "`bash tools/browser.sh` (npm ci in cloudbake/view)", file=str(THREE_BUILD))
    return THREE_BUILD


def sky_faces(skybox: str | Path | None) -> dict[str, np.ndarray]:
    """The faces of --skybox DIR, or the procedural sky."""
    return sky.read_faces(skybox) if skybox else sky.procedural_faces()


def routes(bake: BakeFolder, faces: dict[str, np.ndarray]) -> dict[str, Path | bytes]:
    """URL path → file or bytes: everything the page may fetch."""
    build = three_build()
    table: dict[str, Path | bytes] = {"/": STATIC / "index.html"}
    for path in sorted(STATIC.iterdir()):
        table[f"/static/{path.name}"] = path
    for name in THREE_FILES:
        table[f"/three/{name}"] = build / name
    for name in THREE_ADDONS:
        table[f"/three/{name}"] = build.parent / name
    for rel in bake.files():
        table[f"/bake/{rel}"] = bake.root / rel
    size = next(iter(faces.values())).shape[0]
    table["/scene.json"] = json.dumps(scene_description(bake, size)).encode()
    table["/sky.rgba"] = sky.face_strip(faces).tobytes()
    return table


def _handler(table: dict[str, Path | bytes]) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def do_GET(self) -> None:  # noqa: N802 (http.server's name)
            path = self.path.split("?", 1)[0]
            entry = table.get(path)
            try:
                body = entry.read_bytes() if isinstance(entry, Path) else entry
            except OSError:
                body = None  # removed since the server started: the page reports it
            if body is None:
                self.send_error(404, f"{path} not found")
                return
            suffix = Path(path).suffix if path != "/" else ".html"
            self.send_response(200)
            self.send_header("Content-Type", _TYPES.get(suffix, "application/octet-stream"))
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, format, *args) -> None:  # noqa: A002
            pass  # quiet: the page reports its own errors

    return Handler


@contextmanager
def serving(table: dict[str, Path | bytes], port: int = 0) -> Iterator[str]:
    """Serve `table` on 127.0.0.1 (port 0: a free one) in a thread; yields the address."""
    try:
        server = ThreadingHTTPServer(("127.0.0.1", port), _handler(table))
    except OSError as exc:
        raise CloudbakeError(f"cannot listen on 127.0.0.1:{port}: {exc.strerror}") from None
    server.daemon_threads = True
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join()
