"""The page's sun control (README, "Looking at a bake"): it starts at the bake's own light or
at --sun, keys and the panel move it (and so the relit picture), `view --sun` sets the first
sun and the screenshot's; a bake without six-way maps has no control, says why, and refuses
--sun. Keys, sliders and the colour picker are driven through the browser."""

from __future__ import annotations

import json
import shutil
import threading

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.images import read_image, srgb_decode
from cloudbake.tolerances import TOL
from tests.view_page import page_over, require_browser, tiny_bake, towards_sun

QUERY = "?eye=0,1000,4000&target=0,1000,0&step=fixed"
SHOT = ["--eye", "900,1500,1700", "--target", "150,1200,0", "--size", "160x120"]


@pytest.fixture(scope="module")
def bakes(tmp_path_factory):
    root = tmp_path_factory.mktemp("sun")
    return {"six-way": tiny_bake(root / "sixway", maps=["six-way"]),
            "plain": tiny_bake(root / "plain")}


def _view(*args):
    return CliRunner().invoke(cli, ["view", *map(str, args), "--no-browser"])


def _sun(page) -> dict:
    return page.page.evaluate("() => window.cloudbake.sun()")


def _probe(page) -> np.ndarray:
    got = page.page.evaluate("() => window.cloudbake.probe(0, [0.3, 0.4, 0.87])")
    return np.asarray(got["pixels"], dtype=np.float64)


def _press(page, key: str, times: int = 1) -> None:
    for _ in range(times):
        page.page.keyboard.press(key)


@pytest.mark.slow  # headless Chromium
def test_the_first_sun_is_the_bake_light_or_the_url(bakes):
    require_browser()
    bake = bakes["six-way"]
    light = json.loads((bake / "cumulus" / "atlas.json").read_text())["cloudbake"]["lights"][0]
    with page_over(bake, QUERY) as page:
        sun = _sun(page)
        travel = np.asarray(light["direction"]) / np.linalg.norm(light["direction"])
        assert np.allclose(sun["towards"], -travel, atol=TOL.float32_storage * 10)
        assert sun["colour"] == light["color"] and sun["intensity"] == 1
        assert page.page.locator("#sun").is_visible()
        assert page.page.locator("#overlay").get_attribute("data-sun").startswith("sun az ")
    with page_over(bake, QUERY + "&sun=100,-20") as page:
        sun = _sun(page)
        assert (sun["azimuth"], sun["elevation"]) == (100, -20)
        assert np.allclose(sun["towards"], towards_sun(100, -20), atol=TOL.float64)
        assert page.errors == []


@pytest.mark.slow  # headless Chromium
def test_keys_turn_and_raise_the_sun_and_relight_the_picture(bakes):
    require_browser()
    with page_over(bakes["six-way"], QUERY + "&sun=10,20") as page:
        page.page.mouse.click(100, 200)  # focus the page
        before = _probe(page)
        _press(page, "l", 3)
        _press(page, "j")
        _press(page, "i", 2)
        sun = _sun(page)
        assert (sun["azimuth"], sun["elevation"]) == (20, 30)  # SUN_STEP_DEG = 5 a press
        _press(page, "k", 30)
        assert _sun(page)["elevation"] == -90  # clamped at the nadir
        _press(page, "j", 5)
        assert _sun(page)["azimuth"] == 355  # wrapped round the compass
        assert np.sqrt(np.mean((_probe(page) - before) ** 2)) > 0.01
        assert page.errors == []


@pytest.mark.slow  # headless Chromium
def test_the_panel_sets_azimuth_elevation_intensity_and_colour(bakes):
    require_browser()
    with page_over(bakes["six-way"], QUERY) as page:
        panel = page.page.locator("#sun")
        panel.locator("input[name=azimuth]").fill("123")
        panel.locator("input[name=elevation]").fill("-12")
        before = _probe(page)
        panel.locator("input[name=intensity]").fill("2")
        brighter = _probe(page)
        panel.locator("input[name=colour]").fill("#ff8000")
        sun = _sun(page)
        assert (sun["azimuth"], sun["elevation"], sun["intensity"]) == (123, -12, 2)
        assert sun["colour"] == pytest.approx(srgb_decode(np.array([1.0, 128 / 255, 0.0])),
                                              abs=TOL.float32_storage)
        # twice the light: the lit part doubles (the ambient term does not)
        assert (brighter - before).max() > 0.05
        # keys move the sliders with the sun
        page.page.mouse.click(100, 200)
        _press(page, "l")
        assert panel.locator("input[name=azimuth]").input_value() == "128"
        assert page.errors == []


@pytest.mark.slow  # headless Chromium
def test_a_bake_without_maps_has_no_sun_control_and_says_why(bakes):
    require_browser()
    with page_over(bakes["plain"], QUERY) as page:
        assert page.page.evaluate("() => window.cloudbake.relightable") is False
        assert page.page.locator("#sun").is_hidden()
        page.page.wait_for_function("() => window.cloudbake.frames > 2")
        line = page.page.locator("#overlay").get_attribute("data-sun")
        assert "no six-way maps" in line and "--maps six-way" in line
        assert line in page.page.locator("#overlay").inner_text().splitlines()
        _press(page, "l")
        assert page.errors == []


@pytest.mark.parametrize("screenshot", [False, True])
def test_sun_on_a_bake_without_maps_is_an_error(bakes, tmp_path, screenshot):
    extra = ["--screenshot", tmp_path / "v.png", *SHOT] if screenshot else []
    result = _view(bakes["plain"], "--sun", "90,30", *extra)
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cloudbake: error:"), result.stderr
    assert str(bakes["plain"]) in lines[0] and "no six-way maps" in lines[0]
    assert "serving" not in result.stdout and not (tmp_path / "v.png").exists()


def test_a_missing_map_is_an_error_before_any_server(bakes, tmp_path):
    copy = shutil.copytree(bakes["six-way"], tmp_path / "bake")
    (copy / "cumulus" / "sixway_negative.exr").unlink()
    result = _view(copy)
    assert result.exit_code == 1, result.output
    assert "sixway_negative.exr" in result.stderr and "missing" in result.stderr
    assert "/World/cumulus" in result.stderr and "serving" not in result.stdout


@pytest.mark.parametrize("value", ["abc", "10", "10,95", "10,-90.5", "nan,10", "1,2,3"])
def test_a_bad_sun_is_a_usage_error(bakes, value):
    result = _view(bakes["six-way"], "--sun", value)
    assert result.exit_code == 2, result.output
    assert "--sun" in result.stderr and "serving" not in result.stdout


@pytest.mark.slow  # headless Chromium
def test_screenshots_under_two_suns_differ_and_one_sun_repeats_byte_for_byte(bakes, tmp_path):
    require_browser()
    threads = threading.active_count()
    files = {}
    for name, sun in (("a", "300,35"), ("b", "120,-10"), ("a2", "300,35")):
        files[name] = tmp_path / f"{name}.png"
        result = _view(bakes["six-way"], "--screenshot", files[name], *SHOT, "--sun", sun)
        assert result.exit_code == 0, result.output
    assert files["a"].read_bytes() == files["a2"].read_bytes()
    a, b = read_image(files["a"]), read_image(files["b"])
    changed = np.abs(a - b).max(axis=-1) > 2 / 255
    assert 0.01 < changed.mean() < 0.9  # the cloud changed, the sky did not
    assert threading.active_count() == threads
