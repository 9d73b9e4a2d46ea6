"""The server of `cloudbake view`: prints its 127.0.0.1 address, serves the page, three.js and
the bake's own files, and nothing else."""

from __future__ import annotations

import json
import re
import socket
import urllib.error
import urllib.request

import pytest

from cloudbake.view import app
from tests.view_page import require_three, tiny_bake


@pytest.fixture(scope="module")
def bake(tmp_path_factory):
    require_three()
    return tiny_bake(tmp_path_factory.mktemp("server"), kind="field", particles=200)


def _get(url: str) -> tuple[int, bytes]:
    try:
        with urllib.request.urlopen(url, timeout=10) as response:
            return response.status, response.read()
    except urllib.error.HTTPError as exc:
        return exc.code, b""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_serves_the_page_three_and_the_bake_only(bake):
    port = _free_port()
    lines, seen = [], {}

    def visit():
        address = re.search(r"http://127\.0\.0\.1:(\d+)/", lines[0])
        assert address and int(address.group(1)) == port
        base = address.group(0)
        for path in ("", "static/main.js", "static/impostor.vert.glsl", "three/three.module.js",
                     "scene.json", "sky.rgba", "bake/cumulus_01/atlas.json",
                     "bake/cumulus_01/atlas.png", "bake/report.json", "bake/../pyproject.toml"):
            seen[path] = _get(base + path)

    app.serve(bake, port=port, open_browser=False, echo=lines.append, wait=visit)
    assert all(seen[p][0] == 200 for p in ("", "static/main.js", "three/three.module.js",
                                             "bake/cumulus_01/atlas.png"))
    assert b"importmap" in seen[""][1] and b"void main" in seen["static/impostor.vert.glsl"][1]
    scene = json.loads(seen["scene.json"][1])
    assert len(scene["atlases"]) == 8  # one per cloud of the field
    size = scene["sky"]["size"]
    assert len(seen["sky.rgba"][1]) == 6 * size * size * 4
    assert seen["bake/report.json"][0] == 404 and seen["bake/../pyproject.toml"][0] == 404
    with pytest.raises(urllib.error.URLError):
        urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2)  # the server stopped


def test_a_port_in_use_is_one_clear_error(bake):
    from cloudbake.errors import CloudbakeError

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(CloudbakeError, match=f"cannot listen on 127.0.0.1:{port}"):
            app.serve(bake, port=port, open_browser=False, echo=print, wait=lambda: None)


def _serving_process(bake, *flags):
    import subprocess
    import sys

    command = [sys.executable, "-m", "cloudbake.cli.main", "view", str(bake), "--no-browser",
               "--eye", "1,2,3", "--target", "0,0,0", *flags]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow  # a whole `cloudbake view` process
@pytest.mark.parametrize("signum, code", [("SIGINT", 130), ("SIGTERM", 143)])
def test_cli_prints_the_address_and_stops_on_a_signal(bake, signum, code):
    import signal

    process = _serving_process(bake)
    try:
        line = process.stdout.readline()
        address = re.search(r"http://127\.0\.0\.1:\d+/", line)
        assert address, line + process.stderr.read()
        assert "?eye=1.0,2.0,3.0&target=0.0,0.0,0.0&fov=60.0" in line
        assert _get(address.group(0))[0] == 200
    finally:
        process.send_signal(getattr(signal, signum))
        _, stderr = process.communicate(timeout=30)
    assert process.returncode == code, stderr
    assert f"stopped by {signum}" in stderr and "Traceback" not in stderr
    with pytest.raises(urllib.error.URLError):
        urllib.request.urlopen(address.group(0), timeout=2)  # the server stopped with it


@pytest.mark.slow  # a whole `cloudbake view` process
def test_cli_json_prints_the_address_as_one_document(bake):
    import signal

    process = _serving_process(bake, "--json")
    try:
        first = process.stdout.readline()
        document = first
        while not first.startswith("}"):  # the document is indented, one key a line
            first = process.stdout.readline()
            document += first
        served = json.loads(document)
        assert served["folder"] == str(bake)
        assert served["url"].startswith(f"http://127.0.0.1:{served['port']}/?eye=1.0,2.0,3.0")
        assert _get(f"http://127.0.0.1:{served['port']}/")[0] == 200
    finally:
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=30)
    assert process.returncode == 130, stderr
    assert json.loads(stdout)["exit_code"] == 130  # the stop, as JSON too


@pytest.mark.parametrize("display", [None, ":0"])
def test_opens_the_default_browser_only_where_there_is_a_display(bake, monkeypatch, display):
    import webbrowser

    opened, lines = [], []
    monkeypatch.setattr(webbrowser, "open", opened.append)
    monkeypatch.setattr("sys.platform", "linux")
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if display:
        monkeypatch.setenv("DISPLAY", display)
    else:
        monkeypatch.delenv("DISPLAY", raising=False)
    app.serve(bake, open_browser=True, echo=lines.append, wait=lambda: None)
    address = re.search(r"http://127\.0\.0\.1:\d+/\S*", lines[0]).group(0)
    assert opened == ([address] if display else [])
    assert ("no display" in " ".join(lines)) == (display is None)


def test_every_three_file_served_ships_in_the_wheel():
    """pyproject's artifacts carry each three.js file the server reads (node_modules is
    git-ignored, so the wheel has only what is listed)."""
    import tomllib

    from cloudbake.view.server import THREE_ADDONS, THREE_FILES
    from tests.node_tools import ROOT

    wheel = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["hatch"]["build"][
        "targets"]["wheel"]["artifacts"]
    three = "cloudbake/view/node_modules/three/"
    served = [three + "build/" + f for f in THREE_FILES] + [three + f for f in THREE_ADDONS]
    assert set(served) <= set(wheel)
