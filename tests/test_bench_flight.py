"""bench --flight's bookkeeping on a tiny field (no timing is asserted)."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.images import png_pixels, read_image
from cloudbake.bench.flight import (
    DESCENT_DEG,
    FIELD_ACROSS,
    bench_flight,
    flight_field,
    flight_lits,
    flight_target,
    flight_views,
)
from cloudbake.bench.flight_report import format_flight_table
from cloudbake.fly.flight import FlyOptions, fly_stage, timed_frame
from cloudbake.fly.flight import flight_views as fly_flight_views
from cloudbake.fly.impostor import DEFAULT_TOLERANCE_DEG
from cloudbake.fly.layer import cloud_bounds
from cloudbake.fly.render import FlyRenderer
from cloudbake.fly.skybox import SkyboxDrawer
from cloudbake.fly.view import sphere_visible
from cloudbake.generate import sun
from cloudbake.gl.target import FloatTarget
from cloudbake.shading.model import ModelParams
from cloudbake.sky import procedural_faces
from cloudbake.usd.read import read_stage
from cloudbake.usd.write import write_points_stage


def test_flight_descends_from_outside_into_a_field_mostly_in_view():
    field = flight_field(48, 30, across=FIELD_ACROSS)
    bounds = [cloud_bounds(c) for c in field]
    target = flight_target(bounds)
    views = flight_views(bounds, 192, (1280, 720), 12.0)
    # Beside the centre of the nearest row's middle cloud at the middle frame, 3° down.
    mid = views[95].eye + 0.5 * (views[96].eye - views[95].eye)
    assert np.allclose(mid - target.centre, [0, 0, 0.2 * target.radius])
    steps = np.diff([v.eye for v in views], axis=0)
    assert np.allclose(np.linalg.norm(steps, axis=1), 12.0)
    assert np.allclose(np.degrees(np.arctan2(-steps[:, 1], steps[:, 0])), DESCENT_DEG)
    assert np.allclose([v.forward for v in views], steps[0] / 12.0)  # looks along its path
    # The speed rows' slower flight: from the same start, along the same line, 4 m a frame.
    slow = flight_views(bounds, 192, (1280, 720), 4.0, from_step_m=12.0)
    assert np.allclose(slow[0].eye, views[0].eye)
    assert np.allclose(np.diff([v.eye for v in slow], axis=0), steps[0] / 3.0)
    # It starts outside the field (before every cloud's near side) and ends inside it.
    assert views[0].eye[0] < min(b.centre[0] - b.radius for b in bounds)
    assert views[-1].eye[0] > min(b.centre[0] + b.radius for b in bounds)
    # Most clouds are in the frustum on every frame, at ranges from ~1 km to the field's depth.
    seen = [sum(sphere_visible(v, b.centre, b.radius) for b in bounds) for v in views]
    assert min(seen) > len(bounds) / 2
    ranges = [np.linalg.norm(b.centre - views[0].eye) for b in bounds]
    assert min(ranges) < 1500 and max(ranges) > 7000


class _CountingBar:
    """Stands in for the terminal's progress bar: what it was told, against its total."""

    made: list[_CountingBar] = []

    def __init__(self, total, label, enabled=True):
        self.total, self.done, self.closed = total, 0, False
        _CountingBar.made.append(self)

    def __call__(self, steps):
        self.done += steps

    def close(self):
        self.closed = True


@pytest.mark.slow  # heavy: every flight mode timed on a field
def test_bench_flight_rows(monkeypatch):
    monkeypatch.setattr("cloudbake.bench.flight.ProgressBar", _CountingBar)
    result = bench_flight(clouds=8, particles=30, frames=4, size=(64, 36), sweep=(0.125, 2.0),
                          speeds=(3.0, 12.0), pool_clouds=30, show_progress=True)
    bar, = _CountingBar.made
    # 4 views in direct, 2 tolerances, mipmapped and atlas; then 4 views × (direct, dynamic)
    # of the 3 m/frame flight (12 m is the main flight's own row).
    assert bar.total == 4 * 5 + 4 * 2 == bar.done and bar.closed
    modes = {row["mode"]: row for row in result["modes"]}
    assert set(modes) == {"direct", "dynamic", "atlas", "dynamic, mipmapped"}
    assert modes["direct"]["mean_rms_vs_direct"] == 0.0 and modes["atlas"]["updates"] == 0
    assert [row["tolerance_deg"] for row in result["sweep"]] == [0.125, 2.0]
    assert result["sweep"][0] == modes["dynamic"]  # the default tolerance is the mode's row
    direct = modes["direct"]
    for row in result["sweep"]:
        assert row["speedup_vs_direct"] == direct["seconds_per_frame"] / row["seconds_per_frame"]
        assert row["cloud_speedup_vs_direct"] == (direct["cloud_seconds_per_frame"]
                                                  / row["cloud_seconds_per_frame"])
        # The frame's seconds hold the clouds' and the sky pass after them.
        assert 0.0 < row["cloud_seconds_per_frame"] < row["seconds_per_frame"]
    drawn = result["direct_particles_per_frame"]
    total = drawn * result["frames"]  # whole clouds of 30 particles, at most 8 a frame
    assert 0 < drawn <= 8 * 30 and total == pytest.approx(30 * round(total / 30))
    assert direct["particles_per_frame"] == drawn
    assert direct["clouds_in_view"] == pytest.approx(drawn / 30)
    for row in result["modes"]:  # the same views: the same clouds in view in every mode
        assert row["clouds_in_view"] == direct["clouds_in_view"]
    assert modes["atlas"]["particles_per_frame"] == 0  # it draws baked quads
    assert modes["dynamic"]["particles_per_frame"] == pytest.approx(
        30 * modes["dynamic"]["updates"] / result["frames"])  # particles only in captures
    assert 0.0 < result["floor_seconds_per_frame"]
    assert result["direct_us_per_particle"] == pytest.approx(
        1e6 * direct["cloud_seconds_per_frame"] / drawn)
    assert result["pool"]["clouds"] == 30 and result["pool"]["peak_texels"] > 0
    speeds = result["speeds"]
    assert [row["step_m"] for row in speeds] == [3.0, 12.0]
    assert speeds[1] == dict(modes["dynamic"], step_m=12.0)
    assert speeds[0]["tolerance_deg"] == 0.125 and speeds[0]["updates"] >= 1
    assert speeds[0]["particles_per_frame"] == pytest.approx(30 * speeds[0]["updates"] / 4)
    assert speeds[0]["seconds_per_frame"] > speeds[0]["cloud_seconds_per_frame"] > 0.0
    table = format_flight_table(result)
    assert "pop" in table and "speed 3 m/frame" in table


OCTAVES = ModelParams.named("octaves")


def test_bench_flight_draws_what_fly_draws_for_the_octaves_model(ctx, tmp_path):
    """bench --flight shades its field as `cloudbake fly` does: for a model whose eye pass
    sums K octave rows per light, its direct frames are fly's frames (the PNGs fly wrote)."""
    usda = tmp_path / "field.usda"
    write_points_stage(usda, flight_field(4, 80, spacing=300.0), [sun()])
    options = FlyOptions(mode="direct", frames=2, size=(48, 32), video=False, model=OCTAVES)
    fly_stage(str(usda), str(tmp_path / "fly"), options)
    clouds = read_stage(str(usda)).clouds  # the field as fly read it (float32 in USD)
    renderer = FlyRenderer(ctx, clouds, [sun()], flight_lits(ctx, clouds, OCTAVES), OCTAVES,
                           *options.size, DEFAULT_TOLERANCE_DEG)
    sky, final = SkyboxDrawer(ctx, procedural_faces()), FloatTarget(ctx, *options.size)
    try:
        _, _, views = fly_flight_views(str(usda), renderer.bounds, options)
        for k, view in enumerate(views):
            timed_frame(renderer, sky, final, view, "direct")
            ours = png_pixels(final.read()).astype(int)
            flown = np.rint(read_image(tmp_path / "fly" / "frames" / f"frame_{k:04d}.png")
                            * 255).astype(int)
            assert np.array_equal(ours, flown)
            assert (ours != np.rint(ours.mean())).any()  # a picture, not a flat fill
    finally:
        for thing in (renderer, sky, final):
            thing.release()


def test_bench_flight_runs_every_mode_for_the_octaves_model():
    result = bench_flight(clouds=4, particles=30, frames=2, size=(32, 18), sweep=(0.125,),
                          speeds=(12.0,), pool_clouds=4, model=OCTAVES)
    modes = {row["mode"]: row for row in result["modes"]}
    assert modes["direct"]["mean_rms_vs_direct"] == 0.0
    assert modes["atlas"]["mean_rms_vs_direct"] > 0.0  # baked with the same model, drawn
