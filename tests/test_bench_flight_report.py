"""bench --flight's table and chart, from a result written here by hand (the figures of a real
run are checked in tests/test_bench_flight.py)."""

from __future__ import annotations

import OpenImageIO as oiio

from cloudbake.bench.flight_report import format_flight_table, write_flight_chart


def _row(mode: str, seconds: float, tolerance="", **extra) -> dict:
    return {"mode": mode, "tolerance_deg": tolerance, "seconds_per_frame": seconds,
            "speedup_vs_direct": 0.02 / seconds, "cloud_seconds_per_frame": seconds / 2,
            "cloud_speedup_vs_direct": 0.01 / (seconds / 2), "mean_rms_vs_direct": 0.001,
            "max_rms_vs_direct": 0.004, "updates": 3, "clouds_in_view": 6.5,
            "particles_per_frame": 1234.0, "pop": 0.0002, "screen_frames": 2,
            "screen_max_rms": 0.003, **extra}


def _result(**extra) -> dict:
    dynamic = _row("dynamic", 0.01, 0.125)
    return {"clouds": 8, "particles_per_cloud": 30, "frames": 4, "size": [64, 36],
            "renderer": "llvmpipe", "spacing_m": 1000.0, "step_m": 12.0, "descent_deg": 3.0,
            "modes": [_row("direct", 0.02), dynamic, _row("atlas", 0.004)],
            "sweep": [dynamic, _row("dynamic", 0.008, 2.0)],
            "speeds": [dict(_row("dynamic", 0.009, 0.125), step_m=3.0)],
            "floor_seconds_per_frame": 0.002, "direct_particles_per_frame": 195.0,
            "direct_us_per_particle": 51.28, "pool": {"clouds": 30, "textures_made": 40,
                                                      "peak_mib": 2.5, "unpooled_mib": 9.0},
            **extra}


def test_the_table_has_a_row_per_mode_sweep_and_speed_and_the_floor_it_implies():
    lines = format_flight_table(_result()).splitlines()
    assert lines[0].startswith("flight: 8 clouds × 30 particles, 4 frames at 64x36 on llvmpipe")
    rows = [line.split() for line in lines[2:8]]
    assert [r[0] for r in rows] == ["direct", "dynamic", "atlas", "sweep", "sweep", "speed"]
    assert rows[0][1:3] == ["-", "0.0200"] and rows[3][1] == "0.125" and rows[4][1] == "2"
    assert lines[7].startswith("speed 3 m/frame")
    # no mode can beat direct by more than its frame over the floor: 0.02 / 0.002 = 10×
    assert "no mode can be more than 10.0× faster than direct" in lines[8]
    assert "the sky pass 0.0100 s a frame" in lines[8]  # 0.02 frame − 0.01 of clouds
    assert lines[9] == ("pool on 30 clouds: 40 textures made, peak 2.5 MiB (one screen/2 "
                        "texture each: 9 MiB)")
    assert "dynamic 0.00020, atlas 0.00020" in lines[10]


def test_the_load_is_said_only_where_there_was_one():
    assert "under load (load average 3.0 on 2 cores)" in format_flight_table(
        _result(load_average=3.0, cores=2))
    quiet = format_flight_table(_result(load_average=0.5, cores=2)).splitlines()[0]
    assert ", load average 0.5 on 2 cores" in quiet and "under load" not in quiet
    assert "load average" not in format_flight_table(_result()).splitlines()[0]


def test_the_chart_is_a_png(tmp_path):
    path = write_flight_chart(_result(), tmp_path / "flight.png")
    assert path == tmp_path / "flight.png"
    image = oiio.ImageInput.open(str(path))
    try:
        assert (image.spec().width, image.spec().height) == (640, 400)
    finally:
        image.close()
