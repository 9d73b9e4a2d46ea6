"""`cloudbake fly`: its outputs, their determinism, its bad-input and usage rules."""

from __future__ import annotations

import csv
import json

import av
import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.images import read_image
from cloudbake.fly.flight import COLUMNS
from cloudbake.generate import generate_stage


@pytest.fixture(scope="module")
def field(tmp_path_factory):
    path = tmp_path_factory.mktemp("fly") / "field.usda"
    generate_stage("field", str(path), seed=1, particles=600)
    return path


def _fly(*args):
    return CliRunner().invoke(cli, ["fly", *[str(a) for a in args]], catch_exceptions=False)


def test_fly_writes_frames_video_csv_and_report(field, tmp_path):
    out = tmp_path / "out"
    result = _fly(field, "-o", out, "--frames", 6, "--size", "96x54", "--check", "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["frames"] == 6 and report["mode"] == "dynamic"
    frames = sorted((out / "frames").iterdir())
    assert [p.name for p in frames] == [f"frame_{i:04d}.png" for i in range(6)]
    assert read_image(frames[0]).shape == (54, 96, 4)
    with (out / "flight.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == (*COLUMNS, "rms_vs_direct") and len(rows) == 6
    assert int(rows[0]["updates"]) >= 1  # the first frame captures every visible impostor
    assert report["rms_vs_direct"]["max"] == max(float(r["rms_vs_direct"]) for r in rows)
    with av.open(str(out / "flight.mp4")) as video:
        stream = video.streams.video[0]
        assert stream.codec_context.name == "h264"
        assert sum(1 for _ in video.decode(stream)) == 6


def test_same_input_same_frames_and_video(field, tmp_path):
    for name in ("a", "b"):
        assert _fly(field, "-o", tmp_path / name, "--frames", 3, "--size", "64x36"
                    ).exit_code == 0
    for name in [f"frames/frame_{i:04d}.png" for i in range(3)] + ["flight.mp4"]:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert _fly(field, "-o", tmp_path / "c", "--frames", 1, "--size", "64x36",
                "--no-video").exit_code == 0
    assert not (tmp_path / "c" / "flight.mp4").exists()


def test_a_frame_that_cannot_be_written_leaves_nothing(field, tmp_path, monkeypatch):
    """Frames are written on a writer thread behind the drawing: a failure there still fails
    the flight (exit 1, one line) with no output folder left."""
    import cloudbake.fly.flight as flight

    written = []

    def fail_on_frame_2(path, pixels):
        written.append(path.name)
        if path.name == "frame_0002.png":
            raise OSError(f"disk full writing {path.name}")
        return real(path, pixels)

    real = flight.write_rgba8
    monkeypatch.setattr(flight, "write_rgba8", fail_on_frame_2)
    result = CliRunner().invoke(cli, ["fly", str(field), "-o", str(tmp_path / "out"),
                                      "--frames", 6, "--size", "64x36"])
    assert result.exit_code == 1 and "frame_0002.png" in result.output, result.output
    assert not (tmp_path / "out").exists()
    assert "frame_0002.png" in written and len(written) < 6  # it stopped on the failure


def test_direct_mode_is_its_own_reference(field, tmp_path):
    result = _fly(field, "-o", tmp_path / "d", "--frames", 2, "--size", "64x36", "--mode",
                  "direct", "--check", "--no-video", "--json")
    assert json.loads(result.output)["rms_vs_direct"]["max"] == 0.0


def test_bad_input_is_one_line_and_no_output(tmp_path):
    bad = tmp_path / "missing.usda"
    result = CliRunner().invoke(cli, ["fly", str(bad), "-o", str(tmp_path / "o")])
    assert result.exit_code == 1 and "missing.usda" in result.output
    assert "Traceback" not in result.output and not (tmp_path / "o").exists()


def test_a_bad_camera_prim_names_it(field, tmp_path):
    result = CliRunner().invoke(cli, ["fly", str(field), "-o", str(tmp_path / "o"),
                                      "--camera", "/World/Nope"])
    assert result.exit_code == 1 and "/World/Nope" in result.output
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("args", [["--size", "big"], ["--mode", "fast"], ["--frames", "0"],
                                  ["--tolerance", "0"]])
def test_usage_errors_exit_2(field, tmp_path, args):
    result = CliRunner().invoke(cli, ["fly", str(field), "-o", str(tmp_path / "o"), *args])
    assert result.exit_code == 2


def test_odd_size_with_video_is_a_clear_error(field, tmp_path):
    result = CliRunner().invoke(cli, ["fly", str(field), "-o", str(tmp_path / "o"),
                                      "--frames", 1, "--size", "65x36"])
    assert result.exit_code == 1 and "even" in result.output


def test_frames_show_the_sky_behind_the_clouds(field, tmp_path):
    _fly(field, "-o", tmp_path / "s", "--frames", 1, "--size", "64x36", "--no-video")
    pixels = read_image(tmp_path / "s" / "frames" / "frame_0000.png")
    assert np.all(pixels[..., 3] == 1.0) and pixels[..., 2].mean() > 0.3  # opaque, blue-ish


@pytest.mark.slow  # heavy: a full atlas bake per cloud, then a flight
def test_atlas_mode_bakes_first_and_stays_near_direct(field, tmp_path):
    out = tmp_path / "atlas"
    result = _fly(field, "-o", out, "--frames", 2, "--size", "96x54", "--mode", "atlas",
                  "--check", "--no-video", "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert (out / "bake" / "report.json").is_file()  # baked into OUT/bake
    assert report["totals"]["updates"] == 0  # an atlas never re-renders
    # Far clouds: the baked orthographic frames blend close to the perspective reference.
    assert 0.0 < report["rms_vs_direct"]["mean"] < 0.03


def test_a_skybox_missing_a_face_is_a_clear_error(field, tmp_path):
    from cloudbake.sky import procedural_faces, write_faces

    write_faces(tmp_path / "sky", procedural_faces(8))
    (tmp_path / "sky" / "py.tga").unlink()
    result = CliRunner().invoke(cli, ["fly", str(field), "-o", str(tmp_path / "o"),
                                      "--skybox", str(tmp_path / "sky"), "--frames", "1"])
    assert result.exit_code == 1 and "'py'" in result.output and "sky" in result.output
    assert not (tmp_path / "o").exists()


def test_a_given_skybox_is_drawn(field, tmp_path):
    from cloudbake.sky import FACES, write_faces

    write_faces(tmp_path / "sky", {f: np.full((8, 8, 3), 0.5, np.float32) for f in FACES})
    _fly(field, "-o", tmp_path / "s", "--frames", 1, "--size", "64x36", "--no-video",
         "--skybox", tmp_path / "sky")
    pixels = read_image(tmp_path / "s" / "frames" / "frame_0000.png")
    grey = np.rint(0.5 * 255) / 255  # the face value, through decode and encode
    assert np.mean(np.all(np.abs(pixels[..., :3] - grey) < 1.5 / 255, axis=-1)) > 0.5


def test_the_flight_example_flies_its_camera_past_the_aircraft(tmp_path):
    from pathlib import Path

    example = Path(__file__).resolve().parent.parent / "examples" / "flight.usda"
    result = _fly(example, "-o", tmp_path / "f", "--frames", 3, "--size", "64x36",
                  "--no-video", "--json")
    report = json.loads(result.output)
    assert report["camera"] == "/World/Camera"
    with (tmp_path / "f" / "flight.csv").open() as handle:
        first = next(csv.DictReader(handle))
    assert first["split_impostors"] == "1"  # the aircraft is in the east cloud, in view
