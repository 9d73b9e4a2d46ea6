"""The page itself in headless Chromium: it loads cleanly, input drives the first-person
camera as README "Looking at a bake" says (keys and mouse sent through the browser, not internals),
the overlay names the blended frames, and a missing image is reported on the page."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cloudbake.atlas.runtime import layout_from_manifest
from cloudbake.tolerances import TOL
from cloudbake.view.app import view_query
from tests.view_page import page_over, require_browser, tiny_bake

# slow: headless Chromium
pytestmark = pytest.mark.slow

EYE = (0.0, 1000.0, 4000.0)
TARGET = (0.0, 1000.0, 0.0)
QUERY = "?eye=0,1000,4000&target=0,1000,0&step=fixed"
HOLD_FRAMES = 30


@pytest.fixture(scope="module")
def bake(tmp_path_factory):
    require_browser()
    return tiny_bake(tmp_path_factory.mktemp("page"))


def _camera(page):
    return page.page.evaluate("() => ({ ...window.cloudbake.camera(), "
                              "frames: window.cloudbake.frames })")


def _hold(page, key, modifier=None):
    """Hold `key` for HOLD_FRAMES rendered frames after the page has it; (displacement,
    frames elapsed in all)."""
    before = _camera(page)
    if modifier:
        page.page.keyboard.down(modifier)
    page.page.keyboard.down(key)
    until = page.page.evaluate("() => window.cloudbake.frames") + HOLD_FRAMES
    page.page.wait_for_function(f"() => window.cloudbake.frames >= {until}")
    page.page.keyboard.up(key)
    if modifier:
        page.page.keyboard.up(modifier)
    after = _camera(page)
    return np.subtract(after["position"], before["position"]), after["frames"] - before["frames"]


def test_loads_without_console_errors(bake):
    with page_over(bake, QUERY) as page:
        assert page.state() == {"state": "ready", "error": None}
        page.page.wait_for_function("() => window.cloudbake.frames > 3")
        assert page.errors == []
        # offline: three.js, the page and the bake all come from our own server
        origin = page.page.url.split("?")[0]
        assert any(u.startswith(origin + "three/") for u in page.requests)
        assert all(u.startswith(origin) or u.startswith("data:") for u in page.requests)
        camera = _camera(page)
        assert camera["position"] == list(EYE)
        assert camera["forward"] == pytest.approx([0.0, 0.0, -1.0], abs=TOL.float64_far)


def test_keys_move_along_view_and_sideways(bake):
    with page_over(bake, QUERY) as page:
        page.page.mouse.click(160, 120)  # focus
        start = _camera(page)
        forward, _ = _hold(page, "w")
        assert forward[2] < 0 and np.all(np.abs(forward[:2]) < TOL.float64_far)
        back, _ = _hold(page, "ArrowDown")
        assert back[2] > 0 and abs(back[0]) < TOL.float64_far
        right, _ = _hold(page, "d")
        assert right[0] > 0 and abs(right[2]) < TOL.float64_far
        left, _ = _hold(page, "ArrowLeft")
        assert left[0] < 0 and abs(left[2]) < TOL.float64_far
        assert _camera(page)["yaw"] == start["yaw"]  # moving never turns


def test_shift_is_a_speed_modifier(bake):
    with page_over(bake, QUERY) as page:
        step = page.page.evaluate("() => window.cloudbake.speed") / 60  # step=fixed: 1/60 s
        slow, _ = _hold(page, "w")
        fast, elapsed = _hold(page, "w", modifier="Shift")
    # Every frame with the key held moves one step (5 with Shift): whole numbers of them,
    # and at least the frames waited for while the key was down.
    frames_slow = np.linalg.norm(slow) / step
    frames_fast = np.linalg.norm(fast) / (5 * step)
    assert abs(frames_slow - round(frames_slow)) < TOL.float64_far
    assert abs(frames_fast - round(frames_fast)) < TOL.float64_far
    assert HOLD_FRAMES - 1 <= round(frames_fast) <= elapsed


def test_mouse_turns_yaw_about_y_then_pitch_clamped(bake):
    with page_over(bake, QUERY) as page:
        mouse = page.page.mouse
        mouse.move(160, 120)
        mouse.down()
        mouse.move(260, 120, steps=5)  # 100 px right: turn right, about +Y only
        turned = _camera(page)
        mouse.move(260, 70, steps=5)  # 50 px up: look up
        looked = _camera(page)
        mouse.move(260, -100000, steps=3)  # far up: pitch stops at +89.9°
        clamped = _camera(page)
        mouse.up()
    assert turned["yaw"] < 0 and turned["pitch"] == 0
    assert looked["pitch"] > 0 and looked["yaw"] == turned["yaw"]
    assert clamped["pitch"] == pytest.approx(math.radians(89.9), abs=TOL.float64)
    # yaw first, then pitch about the new right axis: forward from the two angles alone
    yaw, pitch = looked["yaw"], looked["pitch"]
    expected = [-math.sin(yaw) * math.cos(pitch), math.sin(pitch), -math.cos(yaw) * math.cos(pitch)]
    assert looked["forward"] == pytest.approx(expected, abs=TOL.float64)
    # turning right from −Z swings forward towards +X
    assert turned["forward"][0] > 0


def test_overlay_names_the_frames_the_manifest_blends(bake):
    manifest = json.loads((bake / "cumulus" / "atlas.json").read_text())
    section = manifest["cloudbake"]
    centre = np.array(section["bounds"]["centre"])
    eye = centre + np.array([700.0, 900.0, 2500.0])
    query = view_query(eye, centre, step="fixed")
    with page_over(bake, query) as page:
        page.page.mouse.move(160, 120)  # the cloud's centre is at the middle of the screen
        page.page.wait_for_function("() => document.getElementById('overlay').dataset.blend")
        data = page.page.evaluate("() => ({ ...document.getElementById('overlay').dataset })")
        text = page.page.inner_text("#overlay")
    assert data["cloud"] == "cumulus" and "fps" in text
    blend = json.loads(data["blend"])
    direction = (eye - centre) / np.linalg.norm(eye - centre)
    nodes, weights = layout_from_manifest(manifest).blend_frames(direction[None])
    assert blend["frames"] == nodes[0].tolist()
    assert blend["weights"] == pytest.approx(weights[0].tolist(), abs=TOL.float64_far)


def test_missing_image_is_reported_on_the_page_and_console(bake, tmp_path):
    import shutil

    from cloudbake.view.app import prepare, served_page

    copy = shutil.copytree(bake, tmp_path / "bake")
    table = prepare(copy)  # checked while the image was there
    (copy / "cumulus" / "atlas.png").unlink()
    with served_page(table, QUERY, (320, 240)) as page:
        state = page.state()
        banner = page.page.inner_text("#error")
        visible = page.page.is_visible("#error")
        errors = list(page.errors)
    assert state["state"] == "error" and "atlas.png" in state["error"]
    assert visible and "atlas.png" in banner
    assert any("atlas.png" in e and "cloudbake view" in e for e in errors)


def test_several_clouds_drawn_back_to_front_and_culled(tmp_path_factory):
    require_browser()
    folder = tiny_bake(tmp_path_factory.mktemp("field"), kind="field", particles=240)
    centres = {p.parent.name: np.array(json.loads(p.read_text())["cloudbake"]["bounds"]["centre"])
               for p in folder.glob("*/atlas.json")}
    middle = np.mean(list(centres.values()), axis=0)
    eye = middle + np.array([0.0, 2000.0, 9000.0])
    with page_over(folder, view_query(eye, middle, still=1)) as page:
        assert page.state()["state"] == "ready" and page.errors == []
        drawn = page.page.evaluate("() => window.cloudbake.drawn()")
    with page_over(folder, view_query(eye, 2 * eye - middle, still=1)) as page:  # facing away
        behind = page.page.evaluate("() => window.cloudbake.drawn()")
    far_to_near = sorted(centres, key=lambda n: -np.linalg.norm(centres[n] - eye))
    assert drawn == far_to_near and len(drawn) == 8
    assert behind == []


def test_click_locks_the_pointer_and_the_mouse_looks(bake):
    with page_over(bake, QUERY) as page:
        page.page.mouse.click(160, 120)
        page.page.wait_for_function("() => document.pointerLockElement?.id === 'view'")
        before = _camera(page)
        page.page.mouse.move(210, 100, steps=5)  # no button held: pointer lock turns
        page.page.wait_for_function(f"() => window.cloudbake.camera().yaw !== {before['yaw']}")
        after = _camera(page)
    # 50 px right and 20 px up at the page's 0.0025 rad per pixel (controls.js)
    assert after["yaw"] - before["yaw"] == pytest.approx(-50 * 0.0025, abs=TOL.float64_far)
    assert after["pitch"] - before["pitch"] == pytest.approx(20 * 0.0025, abs=TOL.float64_far)


# The live listeners the page's modules (/static/, /three/) added, by the stack that added them:
# every add/removeEventListener goes through these wrappers, installed before any script.
LISTENER_LEDGER = r"""
(() => {
  const live = [];
  const add = EventTarget.prototype.addEventListener;
  const remove = EventTarget.prototype.removeEventListener;
  const capture = (o) => Boolean(typeof o === "boolean" ? o : o?.capture);
  const find = (t, type, l, o) => live.findIndex((e) => e.target === t && e.type === type
    && e.listener === l && e.capture === capture(o));
  EventTarget.prototype.addEventListener = function (type, listener, options) {
    const ours = /\/(static|three)\//.test(new Error().stack);
    if (ours && listener && find(this, type, listener, options) < 0) {
      live.push({ target: this, type, listener, capture: capture(options) });
    }
    return add.call(this, type, listener, options);
  };
  EventTarget.prototype.removeEventListener = function (type, listener, options) {
    const at = find(this, type, listener, options);
    if (at >= 0) live.splice(at, 1);
    return remove.call(this, type, listener, options);
  };
  const name = (t) => (t === window ? "window" : t === document ? "document"
    : t.id || t.tagName?.toLowerCase() || t.constructor.name);
  window.liveListeners = () => live.map((e) => `${name(e.target)}:${e.type}`).sort();
})();
"""


def test_dispose_removes_every_listener_the_page_added(bake):
    with page_over(bake, QUERY) as page:
        page.page.add_init_script(LISTENER_LEDGER)
        page.page.reload()
        page.page.wait_for_function("() => window.cloudbake.frames > 3")
        before = page.page.evaluate("() => window.liveListeners()")
        mouse = page.page.mouse
        mouse.move(160, 120)
        mouse.down()
        mouse.move(200, 120, steps=4)  # a drag turns the camera while the controls listen
        mouse.up()
        turned = _camera(page)
        page.page.evaluate("() => window.cloudbake.dispose()")
        after = page.page.evaluate("() => window.liveListeners()")
        frames = page.page.evaluate("() => window.cloudbake.frames")
        mouse.down()
        mouse.move(300, 60, steps=4)  # the same drag, and keys, once disposed: nothing
        mouse.up()
        page.page.keyboard.down("w")
        page.page.wait_for_timeout(300)
        page.page.keyboard.up("w")
        still = _camera(page)
        errors = list(page.errors)
    for wanted in ("window:keydown", "window:keyup", "window:blur", "window:mouseup",
                   "window:resize", "view:mousedown", "view:mousemove"):
        assert wanted in before
    assert turned["yaw"] < 0
    assert after == []
    assert still["yaw"] == turned["yaw"] and still["position"] == turned["position"]
    assert still["frames"] == frames  # the frame loop stopped
    assert errors == []
