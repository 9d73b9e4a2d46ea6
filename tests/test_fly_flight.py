"""fly/flight.py: the options object refuses a bad option when it is made, and fly_stage
refuses every bad input before a cloud is shaded or baked; what it writes is what the
renderer drew."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cloudbake.atlas.images import png_pixels, read_image
from cloudbake.errors import CloudbakeError
from cloudbake.fly import flight
from cloudbake.fly.flight import FlyOptions, fly_stage
from cloudbake.generate import generate_stage


@pytest.fixture(scope="module")
def field(tmp_path_factory):
    path = tmp_path_factory.mktemp("fly_flight") / "field.usda"
    generate_stage("field", str(path), seed=2, particles=300)
    return path


@pytest.mark.parametrize("change, words", [
    ({"size": (65, 36)}, "even frame size, not 65x36"),
    ({"size": (64, 35)}, "even frame size"),
    ({"size": (1, 36), "video": False}, "--size needs both sides"),
    ({"mode": "fast"}, "unknown mode 'fast'"),
    ({"path": "loop"}, "unknown path 'loop'"),
    ({"frames": 0}, "--frames must be at least 1"),
    ({"fov": 180.0}, "--fov in (0, 180)"),
    ({"tolerance": 0.0}, "--tolerance > 0"),
])
def test_a_bad_option_is_refused_when_the_options_are_made(change, words):
    with pytest.raises(CloudbakeError) as error:
        FlyOptions(**change)
    assert words in str(error.value)


def test_an_odd_size_is_fine_without_the_video():
    assert FlyOptions(size=(65, 37), video=False).size == (65, 37)


@pytest.fixture
def no_work(monkeypatch):
    """Shading or baking a cloud fails the test: the input must be refused before either."""
    def work(*_args, **_kwargs):
        raise AssertionError("a cloud was shaded or baked before the input was checked")

    monkeypatch.setattr(flight, "eye_lits", work)
    monkeypatch.setattr("cloudbake.bake.bake_stage", work)


def test_a_missing_camera_is_refused_before_any_work(field, tmp_path, no_work):
    with pytest.raises(CloudbakeError, match="/World/Nope"):
        fly_stage(str(field), str(tmp_path / "o"), FlyOptions(camera="/World/Nope"))
    assert not (tmp_path / "o").exists()


def test_a_bake_folder_without_the_atlases_is_refused_before_any_work(field, tmp_path,
                                                                       no_work):
    (tmp_path / "empty").mkdir()
    with pytest.raises(CloudbakeError, match="no atlas.json and atlas.exr"):
        fly_stage(str(field), str(tmp_path / "o"),
                  FlyOptions(mode="atlas", bake=str(tmp_path / "empty")))
    assert not (tmp_path / "o").exists()


def test_an_output_that_is_not_ours_is_refused_before_any_work(field, tmp_path, no_work):
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "notes.txt").write_text("mine")
    with pytest.raises(CloudbakeError):
        fly_stage(str(field), str(tmp_path / "o"), FlyOptions(frames=1))
    assert (tmp_path / "o" / "notes.txt").read_text() == "mine"  # left as it was


def test_a_skybox_missing_is_refused_before_any_work(field, tmp_path, no_work):
    with pytest.raises(CloudbakeError):
        fly_stage(str(field), str(tmp_path / "o"), FlyOptions(skybox=str(tmp_path / "nope")))
    assert not (tmp_path / "o").exists()


def test_each_frame_file_is_the_frame_drawn(field, tmp_path, monkeypatch):
    """frames/frame_k.png holds the k-th picture the sky pass made (the renderer's layer over
    the sky), and flight.csv one row per frame with the renderer's figures."""
    drawn = []
    timed = flight.timed_frame

    def keep(renderer, sky, final, view, mode):
        out = timed(renderer, sky, final, view, mode)
        drawn.append((final.read(), out[0]))
        return out

    monkeypatch.setattr(flight, "timed_frame", keep)
    report = fly_stage(str(field), str(tmp_path / "o"),
                       FlyOptions(frames=3, size=(48, 32), video=False))
    assert report["frames"] == 3 and len(drawn) == 3
    rows = (tmp_path / "o" / "flight.csv").read_text().splitlines()
    assert len(rows) == 4
    for k, (picture, stats) in enumerate(drawn):
        written = read_image(tmp_path / "o" / "frames" / f"frame_{k:04d}.png")
        assert np.array_equal(np.rint(written * 255), png_pixels(picture))
        cells = dict(zip(rows[0].split(","), rows[k + 1].split(","), strict=True))
        assert int(cells["updates"]) == stats.updates and int(cells["culled"]) == stats.culled
    saved = json.loads((tmp_path / "o" / "report.json").read_text())
    assert saved["totals"]["updates"] == sum(s.updates for _, s in drawn)
