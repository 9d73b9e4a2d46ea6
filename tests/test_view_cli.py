"""`cloudbake view` on bad input: one line on stderr, exit 1, before any server starts; and
--screenshot writes one view (headless Chromium) with no server left behind."""

from __future__ import annotations

import json
import shutil
import threading

import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.images import read_image
from tests.view_page import require_browser, tiny_bake


@pytest.fixture(scope="module")
def bake(tmp_path_factory):
    return tiny_bake(tmp_path_factory.mktemp("cli"))


def _view(*args):
    return CliRunner().invoke(cli, ["view", *map(str, args), "--no-browser"])


def _fails_cleanly(result, *words):
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cloudbake: error:"), result.stderr
    assert all(w in lines[0] for w in words), lines[0]
    assert "serving" not in result.stdout  # no server was started


def test_not_a_bake_folder(tmp_path):
    _fails_cleanly(_view(tmp_path), "not a bake folder", str(tmp_path))


def test_manifest_failing_its_schema(bake, tmp_path):
    copy = shutil.copytree(bake, tmp_path / "bake")
    path = copy / "cumulus" / "atlas.json"
    manifest = json.loads(path.read_text())
    manifest["cloudbake"]["layout"]["name"] = "spiral"
    path.write_text(json.dumps(manifest))
    _fails_cleanly(_view(copy), "schema", "layout", str(path))


def test_missing_image(bake, tmp_path):
    copy = shutil.copytree(bake, tmp_path / "bake")
    (copy / "cumulus" / "atlas.png").unlink()
    prim = json.loads((copy / "cumulus" / "atlas.json").read_text())["cloudbake"]["cloud"]["prim"]
    _fails_cleanly(_view(copy), "atlas.png", "missing", prim)


def test_bad_skybox(bake, tmp_path):
    _fails_cleanly(_view(bake, "--skybox", tmp_path), "skybox face 'px'")


@pytest.mark.slow  # headless Chromium
def test_screenshot_writes_one_view_and_leaves_no_server(bake, tmp_path):
    require_browser()
    out = tmp_path / "view.png"
    threads = threading.active_count()
    result = _view(bake, "--screenshot", out, "--eye", "0,1000,4000", "--target", "0,1000,0",
                   "--size", "200x120", "--fov", "50")
    assert result.exit_code == 0, result.output
    pixels = read_image(out)
    assert pixels.shape == (120, 200, 4)
    assert pixels[..., :3].std() > 0.01  # a sky gradient and a cloud, not a blank canvas
    assert threading.active_count() == threads
    again = _view(bake, "--screenshot", out, "--eye", "0,1000,4000", "--target", "0,1000,0")
    _fails_cleanly(again, "already exists", "--overwrite")


def test_screenshot_needs_eye_and_target(bake, tmp_path):
    result = _view(bake, "--screenshot", tmp_path / "v.png")
    assert result.exit_code == 2


def test_missing_three_js_names_the_fix(bake, tmp_path, monkeypatch):
    import cloudbake.view.server as server

    monkeypatch.setattr(server, "THREE_BUILD", tmp_path / "nothing")
    _fails_cleanly(_view(bake), "three.js", "tools/browser.sh")
