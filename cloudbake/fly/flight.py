"""`cloudbake fly`: read the stage, shade every cloud once, fly the camera, write the frames,
the video, flight.csv and report.json (README, "Flying through the clouds")."""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from cloudbake import __version__
from cloudbake.atlas.images import png_pixels, write_rgba8
from cloudbake.errors import CloudbakeError
from cloudbake.fly.atlas import AtlasDrawer, check_baked
from cloudbake.fly.impostor import DEFAULT_TOLERANCE_DEG
from cloudbake.fly.layer import cloud_bounds, eye_lits
from cloudbake.fly.modes import FrameStats
from cloudbake.fly.path import PATHS, generated_views
from cloudbake.fly.render import MODES, FlyRenderer
from cloudbake.fly.skybox import SkyboxDrawer
from cloudbake.fly.video import VideoWriter, check_video_size
from cloudbake.fly.view import FlyView
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.gl.target import FloatTarget
from cloudbake.output import staged_directory, write_json
from cloudbake.progress import ProgressBar
from cloudbake.shading.model import ModelParams
from cloudbake.sky import procedural_faces, read_faces
from cloudbake.usd.camera import camera_views
from cloudbake.usd.objects import ObjectTrack
from cloudbake.usd.read import read_stage
from cloudbake.write_queue import WriteQueue

DEFAULT_FRAMES = 120
#: The atlas size of the bake `--mode atlas` runs itself: bounds the GPU memory of many clouds.
ATLAS_LIMIT = 2048
#: Frames whose files may still be being written behind the one drawn (each holds its float
#: picture until then: 14 MiB at 1280x720).
FRAMES_IN_FLIGHT = 2
COLUMNS = ("frame", "time_code", "seconds", "updates", "screen_impostors", "split_impostors",
           "culled", "texels_rendered")


@dataclass(frozen=True)
class FlyOptions:
    """Everything `cloudbake fly` takes besides INPUT and OUT, checked when it is made (a bad
    option is a CloudbakeError before any cloud is shaded or baked)."""

    mode: str = "dynamic"
    frames: int | None = None  #: None: one per time code of the camera, else DEFAULT_FRAMES
    size: tuple[int, int] = (1280, 720)
    fov: float = 60.0  #: vertical, degrees, for a generated path
    tolerance: float = DEFAULT_TOLERANCE_DEG
    camera: str | None = None
    path: str = "through"
    skybox: str | None = None
    bake: str | None = None  #: atlas mode: a `cloudbake bake` output; None: bake into OUT/bake
    video: bool = True
    check: bool = False
    model: ModelParams = field(default_factory=ModelParams)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        if self.mode not in MODES:
            raise CloudbakeError(f"unknown mode {self.mode!r} (one of {', '.join(MODES)})")
        if self.path not in PATHS:
            raise CloudbakeError(f"unknown path {self.path!r} (one of {', '.join(PATHS)})")
        if self.frames is not None and self.frames < 1:
            raise CloudbakeError(f"--frames must be at least 1 (got {self.frames})")
        if min(self.size) < 2 or not (0.0 < self.fov < 180.0) or not self.tolerance > 0.0:
            raise CloudbakeError("--size needs both sides ≥ 2, --fov in (0, 180), "
                                 "--tolerance > 0")
        if self.video:
            check_video_size(*self.size)


def flight_views(input_path: str, bounds, options: FlyOptions,
                 also: list[float] = ()) -> tuple[str, list, list[FlyView]]:
    """(camera name, time codes, views): the stage's camera (its frames spanning its samples
    and `also`, the animated objects'), else the generated path (frame i at time code i)."""
    width, height = options.size
    found = camera_views(input_path, options.camera, options.frames, width, height, also)
    if found is not None:
        return found
    frames = options.frames or DEFAULT_FRAMES
    views = generated_views(options.path, bounds, frames, width, height, options.fov)
    return f"path:{options.path}", [float(i) for i in range(frames)], views


def fly_stage(input_path: str, out: str, options: FlyOptions, *, overwrite: bool = False,
              show_progress: bool = False) -> dict:
    """Fly through the stage's clouds; write OUT/frames, flight.mp4, flight.csv, report.json.
    Every input is checked (stage, skybox, camera, --bake folder, OUT) before any cloud is
    shaded or baked (`options` checked itself when it was made)."""
    scene = read_stage(input_path)
    faces = read_faces(options.skybox) if options.skybox else procedural_faces()
    track = ObjectTrack(input_path)
    camera, times, views = flight_views(input_path, [cloud_bounds(c) for c in scene.clouds],
                                        options, track.times)
    if options.mode == "atlas" and options.bake is not None:
        check_baked(options.bake, scene.clouds)
    with staged_directory(out, overwrite=overwrite, inputs=[input_path]) as staging:
        ctx = shared_context()
        lits = eye_lits(ctx, scene.clouds, scene.lights, options.model)
        atlas = _atlas(ctx, input_path, scene, options, staging)
        renderer = FlyRenderer(ctx, scene.clouds, scene.lights, lits, options.model,
                               *options.size, options.tolerance, track.at(times[0]), atlas)
        try:
            rows = _fly(ctx, renderer, faces, times, views, options, staging, show_progress,
                        track.at if track.animated else None)
            _write_csv(staging / "flight.csv", rows, options.check)
            report = _report(input_path, options, camera, rows, renderer, ctx)
            write_json(staging / "report.json", report)
        finally:
            renderer.release()
    return dict(report, output=str(out))


def _fly(ctx, renderer: FlyRenderer, faces, times, views, options: FlyOptions,
         staging: Path, show_progress: bool, objects_at=None) -> list[dict]:
    """Render every frame (with `objects_at(time code)` when objects are animated); write its
    PNG and add it to the video; the CSV rows."""
    width, height = options.size
    sky, final = SkyboxDrawer(ctx, faces), FloatTarget(ctx, width, height)
    bar = ProgressBar(len(views), "flying", show_progress)
    (staging / "frames").mkdir()
    video = VideoWriter(staging / "flight.mp4", width, height) if options.video else None
    rows, behind = [], []
    try:
        # Writer threads encode frame k while the GL thread draws k + 1: its PNG in `pngs`,
        # its video frame in `videos`, one thread so the video takes its frames in order (each
        # waits for its PNG job, which makes the 8-bit pixels for both). The loop waits once
        # FRAMES_IN_FLIGHT frames are behind it.
        with WriteQueue(workers=2) as pngs, WriteQueue(workers=1) as videos:
            for index, (code, view) in enumerate(zip(times, views, strict=True)):
                if objects_at is not None:
                    renderer.move_objects(objects_at(code))
                rows.append(_frame(renderer, sky, final, view, options, index, code))
                png = pngs.submit(_write_frame, staging / "frames" / f"frame_{index:04d}.png",
                                  final.read())
                behind.append([png] if video is None else
                              [png, videos.submit(lambda job: video.add(job.result()), png)])
                if len(behind) > FRAMES_IN_FLIGHT:
                    oldest = behind[-1 - FRAMES_IN_FLIGHT]
                    pngs.wait(oldest[:1])
                    videos.wait(oldest[1:])
                bar(1)
        if video is not None:
            video.close()
    finally:
        bar.close()
        for thing in (sky, final):
            thing.release()
    return rows


def _write_frame(path: Path, picture) -> np.ndarray:
    """One frame's PNG (a writer job: numpy, OIIO); its 8-bit RGB for the video."""
    pixels = png_pixels(picture)  # opaque: the sky is under every pixel
    write_rgba8(path, pixels)
    return pixels[..., :3]


def _atlas(ctx, input_path: str, scene, options: FlyOptions, staging: Path):
    """The atlas drawer of `--mode atlas` (baking into OUT/bake first without --bake)."""
    if options.mode != "atlas":
        return None
    folder = options.bake
    if folder is None:
        from cloudbake.bake import bake_stage
        from cloudbake.config import BakeOptions

        folder = staging / "bake"
        bake_stage(input_path, str(folder), replace(BakeOptions(), max_atlas=ATLAS_LIMIT,
                                                    model=options.model))
    return AtlasDrawer(ctx, folder, scene.clouds)


def timed_frame(renderer: FlyRenderer, sky: SkyboxDrawer, final: FloatTarget, view: FlyView,
                mode: str) -> tuple[FrameStats, float, float]:
    """Draw one frame into `final` as a renderer spends it: (figures, seconds, of which the
    clouds' seconds). Seconds: the cloud layer (cleared, then drawn in `mode`) and the sky with
    the layer over it, every GL command finished (ctx.finish()); no read-back and no file
    output (README, "seconds")."""
    started = time.perf_counter()
    stats = renderer.render(view, mode)
    renderer.ctx.finish()
    clouds = time.perf_counter() - started
    sky.draw(final.fbo, view, renderer.target.texture)
    renderer.ctx.finish()
    return stats, time.perf_counter() - started, clouds


def _frame(renderer: FlyRenderer, sky: SkyboxDrawer, final: FloatTarget, view: FlyView,
           options: FlyOptions, index: int, code: float) -> dict:
    reference = None
    if options.check:
        renderer.render(view, "direct")
        reference = renderer.read()
        renderer.ctx.finish()
    stats, seconds, _ = timed_frame(renderer, sky, final, view, options.mode)
    row = {"frame": index, "time_code": code, "seconds": seconds, **stats.__dict__}
    if reference is not None:
        row["rms_vs_direct"] = float(np.sqrt(np.mean((renderer.read() - reference) ** 2)))
    return row


def _write_csv(path: Path, rows: list[dict], check: bool) -> None:
    columns = COLUMNS + (("rms_vs_direct",) if check else ())
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(columns)
        for row in rows:
            writer.writerow([_cell(row[c]) for c in columns])


def _cell(value) -> str:
    return repr(value) if isinstance(value, float) else str(value)  # repr round-trips


def _report(input_path: str, options: FlyOptions, camera: str, rows: list[dict],
            renderer: FlyRenderer, ctx) -> dict:
    totals = {k: int(sum(r[k] for r in rows)) for k in COLUMNS[3:]}
    means = {k: float(np.mean([r[k] for r in rows])) for k in COLUMNS[2:]}
    report = {
        "cloudbake": {"version": __version__},  # marks the folder as ours (--overwrite)
        "input": str(input_path), "mode": options.mode, "camera": camera,
        "tolerance_deg": options.tolerance, "frames": len(rows),
        "size": list(options.size), "totals": totals, "means": means,
        "texture_pool": {"made": renderer.pool.made, "peak_texels": renderer.pool.peak_texels},
        "renderer": renderer_info(ctx),
    }
    if options.check:
        errors = [r["rms_vs_direct"] for r in rows]
        report["rms_vs_direct"] = {"mean": float(np.mean(errors)), "max": float(np.max(errors))}
    return report
