"""`cloudbake bench --flight`: one flight through a generated field, in one run, in every
mode (seconds per frame, rms against direct), a sweep of the translation tolerance, and the
texture pool's memory on a large field (README, "Flying through the clouds")."""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from cloudbake.fly.atlas import AtlasDrawer
from cloudbake.fly.flight import timed_frame
from cloudbake.fly.impostor import DEFAULT_TOLERANCE_DEG
from cloudbake.fly.layer import eye_lits
from cloudbake.fly.modes import FrameStats
from cloudbake.fly.path import NEAR_FRACTION, generated_views
from cloudbake.fly.render import FlyRenderer
from cloudbake.fly.skybox import SkyboxDrawer
from cloudbake.fly.view import FlyView
from cloudbake.generate import cumulus_arrays, sun
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.gl.target import FloatTarget
from cloudbake.progress import Progress, ProgressBar
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams
from cloudbake.sky import procedural_faces

SWEEP_DEG = (0.03, 0.0625, 0.125, 0.25, 0.5, 1.0, 2.0)
#: Metres per frame of the speed rows (the same flight, slower, at the default tolerance):
#: 60 m/s (a light aircraft) and 240 m/s (an airliner's cruise) at 60 frames/s, and the main
#: flight's 12 m (360 m/s at 30 frames/s).
SPEED_STEPS_M = (1.0, 4.0, 12.0)
SIZE = (1280, 720)
OFF_CENTRE = 0.2
#: The flight's descent below the horizontal (a shallow approach into the field).
DESCENT_DEG = 3.0
#: The benchmark field: FIELD_ROWS rows one behind the other of FIELD_ACROSS clouds each.
FIELD_ACROSS, FIELD_ROWS = 6, 8
MIPMAPPED = "mipmapped"


def flight_field(count: int, particles: int, seed: int = 7, spacing: float = 1000.0,
                 across: int | None = None) -> list[Cloud]:
    """`count` cumulus of `particles` each, 150–400 m across, on a jittered grid `spacing` m
    apart (a flight simulator's sky: clouds a kilometre or so apart): rows of `across` clouds
    along z, one behind the other along +x (None: a square grid)."""
    rng = np.random.default_rng(seed)
    side = across or int(np.ceil(np.sqrt(count)))
    rows = int(np.ceil(count / side))
    clouds = []
    for i in range(count):
        grid = ((i // side - (rows - 1) / 2, i % side - (side - 1) / 2) if across
                else (i % side - (side - 1) / 2, i // side - (side - 1) / 2))  # (x, z)
        centre = np.array(grid) * spacing + rng.uniform(-120.0, 120.0, 2)
        positions, radii = cumulus_arrays(rng, particles, float(rng.uniform(150, 400)), centre)
        clouds.append(Cloud.from_arrays(f"c{i:03d}", positions, radii, path=f"/World/c{i:03d}"))
    return clouds


def flight_lits(ctx, field: list[Cloud], params: ModelParams) -> list[np.ndarray]:
    """The field under the benchmark's sun, shaded as `cloudbake fly` shades (eye_lits)."""
    return eye_lits(ctx, field, [sun()], params)


def flight_target(bounds, spacing: float = 1000.0):
    """The cloud the flight passes through: the larger of the nearest row's two middle ones."""
    near_x = min(b.centre[0] for b in bounds)
    row = [b for b in bounds if b.centre[0] < near_x + spacing / 2]
    middle_z = np.mean([b.centre[2] for b in bounds])
    middle = sorted(row, key=lambda b: abs(b.centre[2] - middle_z))[:2]
    return max(middle, key=lambda b: b.radius)


def flight_views(bounds, frames: int, size: tuple[int, int], step_m: float,
                 spacing: float = 1000.0, *, from_step_m: float | None = None) -> list[FlyView]:
    """A straight flight at `step_m` metres per frame (12 m: 360 m/s at 30 frames/s), DESCENT_DEG
    down along +x, looking along its path: it starts outside the field, passes the centre of
    the nearest row's middle cloud (flight_target) OFF_CENTRE of its radius to the side at the
    middle frame (dead on the centre the parallax metric sees no error at all: near and far
    points stay in line), then flies on into the field, whose other rows lie ahead.

    `from_step_m`: start where the flight at that step starts, and fly `frames` frames on at
    `step_m` (a slower flight from the same place, along the same line)."""
    target = flight_target(bounds, spacing)
    near = NEAR_FRACTION * min(b.radius for b in bounds)
    slope = np.radians(DESCENT_DEG)
    forward = np.array([np.cos(slope), -np.sin(slope), 0.0])
    start = -(frames - 1) / 2 * (step_m if from_step_m is None else from_step_m)
    offsets = start + np.arange(frames) * step_m
    side = np.array([0.0, 0.0, OFF_CENTRE * target.radius])
    return [FlyView(target.centre + side + x * forward, forward, np.array([0.0, 1.0, 0.0]),
                    60.0, *size, near, 1e5) for x in offsets]


def _baked(ctx, field: list[Cloud], folder: Path, params: ModelParams) -> AtlasDrawer:
    from cloudbake.bake import bake_stage
    from cloudbake.config import BakeOptions
    from cloudbake.usd.write import write_points_stage

    write_points_stage(folder / "field.usda", field, [sun()])
    options = replace(BakeOptions(), frames=12, max_atlas=2048, format=("exr",), model=params)
    bake_stage(str(folder / "field.usda"), str(folder / "bake"), options)
    return AtlasDrawer(ctx, folder / "bake", field)


def bench_flight(*, clouds: int = FIELD_ACROSS * FIELD_ROWS, particles: int = 2000,
                 frames: int = 192, step_m: float = 12.0, spacing: float = 1000.0,
                 size: tuple[int, int] = SIZE, sweep=SWEEP_DEG, speeds=SPEED_STEPS_M,
                 pool_clouds: int = 500, model: ModelParams | None = None,
                 show_progress: bool = False) -> dict:
    """Rows per mode, per swept tolerance and per speed (`speeds`: metres per frame; the
    one equal to `step_m` is the main flight's row), the pop on screen-impostor frames, and
    the pool's figures on `pool_clouds` clouds. Every frame of every mode is timed as
    `cloudbake fly` times it (timed_frame: the procedural sky included); with
    `show_progress`, a bar counts the frames drawn in every mode. `model`: the shading
    model (None: the default), shaded and drawn as `cloudbake fly` does (eye_lits)."""
    load_at_start = os.getloadavg()[0]
    ctx = shared_context()
    field = flight_field(clouds, particles, spacing=spacing, across=FIELD_ACROSS)
    params = model or ModelParams()
    lits = flight_lits(ctx, field, params)
    tolerances = sorted(set(sweep) | {DEFAULT_TOLERANCE_DEG})
    bar = ProgressBar(flight_steps(frames, len(tolerances), speeds, step_m), "flying",
                      show_progress)
    try:
        rows = _flights(ctx, field, particles, lits, params, tolerances, frames, step_m,
                        spacing, size, speeds, bar)
    finally:
        bar.close()
    return {**rows, "pool": bench_pool(pool_clouds, size),
            "renderer": renderer_info(ctx)["renderer"], "frames": frames, "clouds": clouds,
            "particles_per_cloud": particles, "size": list(size), "step_m": step_m,
            "spacing_m": spacing, "descent_deg": DESCENT_DEG,
            "load_average": (load_at_start + os.getloadavg()[0]) / 2,  # 1-minute, at both ends
            "cores": os.cpu_count()}


def _flights(ctx, field: list[Cloud], particles: int, lits, params: ModelParams, tolerances,
             frames: int, step_m: float, spacing: float, size: tuple[int, int], speeds,
             progress: Progress) -> dict:
    """The main flight in every mode and tolerance, then the other speeds' flights."""
    clouds = len(field)

    def renderer(tolerance=DEFAULT_TOLERANCE_DEG, **kwargs) -> FlyRenderer:
        return FlyRenderer(ctx, field, [sun()], lits, params, *size, tolerance, **kwargs)

    with tempfile.TemporaryDirectory() as tmp:
        renderers = {t: renderer(t) for t in tolerances}
        renderers[MIPMAPPED] = renderer(mipmaps=True)  # the road not taken, measured
        renderers["atlas"] = renderer(atlas=_baked(ctx, field, Path(tmp), params))
    reference_renderer = renderers[DEFAULT_TOLERANCE_DEG]
    views = flight_views(reference_renderer.bounds, frames, size, step_m, spacing)
    runs = {key: _Run(clouds) for key in ["direct", *renderers]}
    previous: dict = {}
    frame = (SkyboxDrawer(ctx, procedural_faces()), FloatTarget(ctx, *size))
    floor = []
    for view in views:
        floor.append(_floor(reference_renderer, frame, view))
        reference, spent, stats = _timed(reference_renderer, frame, view, "direct")
        runs["direct"].add(spent, 0.0, stats, reference, None, None)
        runs["direct"].particles += (clouds - stats.culled) * particles
        for key, drawer in renderers.items():
            image, spent, stats = _timed(drawer, frame, view,
                                         "atlas" if key == "atlas" else "dynamic")
            runs[key].add(spent, _rms(image, reference), stats, image, previous.get(key),
                          previous.get("direct"), reference)
            runs[key].particles += 0 if key == "atlas" else stats.updates * particles
            previous[key] = image
        previous["direct"] = reference
        progress(1 + len(renderers))
    for thing in renderers.values():
        thing.release()
    direct = runs["direct"]
    direct.updates = 0  # its stats count the clouds drawn: it captures nothing
    modes = [direct.row("direct", "", direct),
             runs[DEFAULT_TOLERANCE_DEG].row("dynamic", DEFAULT_TOLERANCE_DEG, direct),
             runs["atlas"].row("atlas", "", direct),
             runs[MIPMAPPED].row("dynamic, mipmapped", DEFAULT_TOLERANCE_DEG, direct)]
    sweep_rows = [runs[t].row("dynamic", t, direct) for t in tolerances]
    speed_rows = [dict(modes[1], step_m=step) if step == step_m
                  else _speed_row(renderer(), frame, frames, size, step, step_m, spacing,
                                  particles, progress)
                  for step in speeds]
    for thing in frame:
        thing.release()
    drawn = direct.particles / len(views)
    return {"modes": modes, "sweep": sweep_rows, "speeds": speed_rows,
            "direct_particles_per_frame": drawn, "floor_seconds_per_frame": float(np.mean(floor)),
            "direct_us_per_particle": 1e6 * float(np.mean(direct.cloud_seconds)) / drawn}


def _speed_row(renderer: FlyRenderer, frame, frames: int, size: tuple[int, int], step_m: float,
               main_step_m: float, spacing: float, particles: int, progress: Progress) -> dict:
    """The dynamic row (against direct, in the same frames) of `frames` frames at `step_m`
    metres per frame from where the main flight starts, along its line, on a renderer of its
    own (no capture carried over from another flight)."""
    direct, dynamic = _Run(len(renderer.bounds)), _Run(len(renderer.bounds))
    try:
        for view in flight_views(renderer.bounds, frames, size, step_m, spacing,
                                 from_step_m=main_step_m):
            reference, spent, stats = _timed(renderer, frame, view, "direct")
            direct.add(spent, 0.0, stats, reference, None, None)
            image, spent, stats = _timed(renderer, frame, view, "dynamic")
            dynamic.add(spent, _rms(image, reference), stats, image, None, None)
            dynamic.particles += stats.updates * particles
            progress(2)
    finally:
        renderer.release()
    return dict(dynamic.row("dynamic", DEFAULT_TOLERANCE_DEG, direct), step_m=step_m)


def flight_steps(frames: int, tolerances: int, speeds, step_m: float) -> int:
    """The frames bench_flight draws in all (what its `progress` counts to): each view in
    direct, every swept tolerance, mipmapped and atlas; two per view of each other speed."""
    return frames * (1 + tolerances + 2) + 2 * frames * sum(s != step_m for s in speeds)


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


class _Run:
    """One mode's figures over the flight."""

    def __init__(self, clouds: int):
        self.clouds = clouds
        self.seconds, self.cloud_seconds, self.errors = [], [], []
        self.updates, self.screen_frames, self.particles, self.in_view = 0, 0, 0, []
        self.pop = 0.0  #: max over frames of (its frame-to-frame change − direct's)
        self.screen_error = 0.0  #: max rms on frames with a screen impostor

    def add(self, spent, error, stats, image, before, direct_before, direct=None):
        self.seconds.append(spent[0])
        self.cloud_seconds.append(spent[1])
        self.errors.append(error)
        if stats is not None:
            self.in_view.append(self.clouds - stats.culled)
            self.updates += stats.updates
            if stats.screen_impostors:
                self.screen_frames += 1
                self.screen_error = max(self.screen_error, error)
        if before is not None and direct_before is not None and direct is not None:
            self.pop = max(self.pop, _rms(image, before) - _rms(direct, direct_before))

    def row(self, mode: str, tolerance, direct: _Run) -> dict:
        seconds, clouds = float(np.mean(self.seconds)), float(np.mean(self.cloud_seconds))
        return {"mode": mode, "tolerance_deg": tolerance, "seconds_per_frame": seconds,
                "speedup_vs_direct": float(np.mean(direct.seconds)) / seconds,
                "cloud_seconds_per_frame": clouds,
                "cloud_speedup_vs_direct": float(np.mean(direct.cloud_seconds)) / clouds,
                "mean_rms_vs_direct": float(np.mean(self.errors)),
                "max_rms_vs_direct": float(np.max(self.errors)), "updates": self.updates,
                "clouds_in_view": float(np.mean(self.in_view)),
                "particles_per_frame": self.particles / len(self.seconds),
                "screen_frames": self.screen_frames, "screen_max_rms": self.screen_error,
                "pop": self.pop}


def _timed(renderer: FlyRenderer, frame, view, mode: str) -> tuple[np.ndarray, tuple,
                                                                  FrameStats]:
    """The frame's cloud layer, its (seconds, clouds' seconds) and its figures."""
    stats, seconds, clouds = timed_frame(renderer, *frame, view, mode)
    return renderer.read(), (seconds, clouds), stats


def _floor(renderer: FlyRenderer, frame, view) -> float:
    """The frame floor: the cloud layer cleared, no cloud drawn, the sky with it laid over."""
    sky, final = frame
    renderer.ctx.finish()
    started = time.perf_counter()
    renderer.fbo.use()
    renderer.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
    sky.draw(final.fbo, view, renderer.target.texture)
    renderer.ctx.finish()
    return time.perf_counter() - started


def bench_pool(count: int, size: tuple[int, int], frames: int = 24) -> dict:
    """A flight over `count` small clouds: textures made and the pool's peak texels, against
    one screen/2-sized texture per cloud (what no pool and no culling would hold)."""
    ctx = shared_context()
    field = flight_field(count, 40, seed=11)
    lits = flight_lits(ctx, field, ModelParams())
    renderer = FlyRenderer(ctx, field, [sun()], lits, ModelParams(), *size,
                           DEFAULT_TOLERANCE_DEG)
    try:
        peak_out = 0
        for view in generated_views("orbit", renderer.bounds, frames, *size, 60.0):
            renderer.render(view, "dynamic")
            peak_out = max(peak_out, renderer.pool.out)
        half = 1 << (max(size) // 2 - 1).bit_length()
        per_texel = renderer.texture_bytes_per_texel
        return {"clouds": count, "frames": frames, "textures_made": renderer.pool.made,
                "peak_checked_out": peak_out, "peak_texels": renderer.pool.peak_texels,
                "peak_mib": renderer.pool.peak_texels * per_texel / 2**20,
                "unpooled_mib": count * half * half * per_texel / 2**20}
    finally:
        renderer.release()
