"""Bake benchmark: a bake's GL work vs a bare instanced-billboard draw (README, "Benchmarks").

Both draw the same particles into the same atlas layout in the same process. The bake is
timed whole, as `cloudbake bake` runs it on the device: the light pass, the upload, every frame
and the read-back of the float atlas to host memory. The bare draw is the fill-rate floor of
the GL implementation: the frames only, constant colour, no sort, no kernel, one instanced quad
per particle, nothing read back. (Encoding the PNG and EXR files is CPU work after the device is
done; `bake --timings` reports it as `files`.) Beside them, the whole `cloudbake bake` command
on the same cloud written as a stage, into the same atlas, timed from outside as a user waits for
it: process start-up and imports, reading the stage, planning, the bake and every file.
Repeats alternate bake, bare and whole so that load from other processes falls on all alike;
wall and process CPU seconds (llvmpipe's threads included) are both kept.
"""

from __future__ import annotations

import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.bench.bake_files import files_seconds, format_files_table
from cloudbake.errors import CloudbakeError
from cloudbake.generate import generate
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.views.camera import frame_up
from cloudbake.views.layouts import make_layout

#: (frames, tile) that `cloudbake bake` chooses by default for the generator's cumulus.
DEFAULT_ATLAS = (16, 256)


def _draw_frames(ctx, atlas: AtlasLayout, directions: np.ndarray,
                 draw: Callable[[object], EyePass | None], read_all: bool) -> tuple[float, float]:
    """(wall, CPU) seconds of `draw(fbo)` (which renders every frame) and the wait or read."""
    target = FloatTarget(ctx, atlas.width, atlas.height)
    target.clear()
    ctx.finish()
    started, cpu_started = time.perf_counter(), time.process_time()
    eye = draw(target)
    if read_all:
        target.read_view()  # the atlas to host memory, as a bake does
    else:
        target.finish()  # waits for the GPU
    seconds, cpu_seconds = time.perf_counter() - started, time.process_time() - cpu_started
    if eye is not None:
        eye.release()
    target.release()
    return seconds, cpu_seconds


def _every_frame(eye: EyePass, fbo, atlas: AtlasLayout, directions: np.ndarray) -> None:
    for row, col in atlas.cells():
        d = directions[row, col]
        eye.render(fbo, atlas.gl_viewport(row, col), d, frame_up(d))


def _bake(ctx, cloud: Cloud, lights: list[Light], params: ModelParams, atlas: AtlasLayout,
          directions: np.ndarray):
    """draw() for a whole bake: light pass, upload, frames (returns the EyePass to release)."""
    def draw(fbo) -> EyePass:
        shaded = shade(ctx, cloud, lights, params)
        eye = EyePass(ctx, cloud, lights, shaded.lit, params)
        _every_frame(eye, fbo, atlas, directions)
        return eye
    return draw


def _cloudbake_command() -> list[str]:
    """The installed `cloudbake` script beside this Python, else the CLI module run by it."""
    script = Path(sys.executable).with_name("cloudbake")
    return [str(script)] if script.exists() else [sys.executable, "-m", "cloudbake.cli.main"]


def _whole_bake(stage: Path, out: Path, frames: int, cell: int, *extra: str
                ) -> tuple[tuple[float, float], dict]:
    """(wall, CPU) seconds of one `cloudbake bake STAGE -o OUT` process (CPU: all its
    threads, from the kernel's account of the finished child), and its report. 16 × 16
    frames of 256 px are the defaults' choice for the generator's cumulus, so the command
    runs with the defaults (choosing them included); other sizes (small test runs) are given
    explicitly. Either way the caller checks the atlas is the bare draw's. `extra`: more
    options (`--maps none`)."""
    given = [] if (frames, cell) == DEFAULT_ATLAS else ["--frames", str(frames), "--tile",
                                                        str(cell)]
    command = [*_cloudbake_command(), "bake", str(stage), "-o", str(out), "--overwrite", "-q",
               *given, *extra]
    cpu_before = _children_cpu()
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - started, _children_cpu() - cpu_before
    if done.returncode != 0:
        raise CloudbakeError(f"the timed bake failed: {done.stderr.strip()}", file=str(stage))
    return seconds, json.loads((out / "report.json").read_text(encoding="utf-8"))


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def bench_bake(particles: int = 10_000, frames: int = 16, cell: int = 256, gutter: int = 8,
               seed: int = 0, repeats: int = 3, whole: bool = True) -> dict:
    """Seconds of a bake's GL work, of the bare floor and (with `whole`) of the whole
    `cloudbake bake` process at the defaults (the depth map on), with `--maps none` (issue
    #24's "at most 25 % more bake time") and with `--maps depth,spread` (volumetric
    parallax); the best of `repeats` each, all alternating."""
    ctx = shared_context()
    clouds, lights = generate("cumulus", seed, particles)
    cloud: Cloud = clouds[0]
    params = ModelParams()
    layout = make_layout("hemi-octahedral", frames)
    atlas = AtlasLayout(layout.cols, layout.rows, cell, gutter)
    directions = layout.frame_directions()
    bake = _bake(ctx, cloud, lights, params, atlas, directions)
    bare = EyePass(ctx, cloud, [], np.zeros((0, len(cloud), 3)), params, bare=True)
    shade(ctx, cloud, lights, params)  # compile the light pass outside the timing
    folder = Path(tempfile.mkdtemp(prefix="cloudbake-bench-"))
    bake_runs, bare_runs, whole_runs, plain_runs, spread_runs, files = [], [], [], [], [], {}
    try:
        if whole:
            from cloudbake.generate import generate_stage

            generate_stage("cumulus", str(folder / "cumulus.usda"), seed=seed,
                           particles=particles)
        for _ in range(repeats):
            bake_runs.append(_draw_frames(ctx, atlas, directions, bake, read_all=True))
            bare_runs.append(_draw_frames(
                ctx, atlas, directions,
                lambda fbo: _every_frame(bare, fbo, atlas, directions), read_all=False))
            if whole:
                seconds, report = _whole_bake(folder / "cumulus.usda", folder / "bake",
                                              frames, cell)
                _check_same_atlas(report, layout, atlas, depth=True)
                whole_runs.append(seconds)
                seconds, report = _whole_bake(folder / "cumulus.usda", folder / "plain",
                                              frames, cell, "--maps", "none")
                _check_same_atlas(report, layout, atlas, depth=False)
                plain_runs.append(seconds)
                seconds, report = _whole_bake(folder / "cumulus.usda", folder / "spread",
                                              frames, cell, "--maps", "depth,spread")
                _check_same_atlas(report, layout, atlas, depth=True)
                if "volumetric_rel_rms" not in report["clouds"][0]["reconstruction"]:
                    raise CloudbakeError("the timed bake was to be made with its spread map")
                spread_runs.append(seconds)
        if whole:  # the files alone, from an atlas already rendered (bench/bake_files.py)
            given = (frames, cell) != DEFAULT_ATLAS
            files = files_seconds(folder / "cumulus.usda", frames if given else "auto",
                                  cell if given else "auto", repeats)
    finally:
        bare.release()
        shutil.rmtree(folder, ignore_errors=True)
    bake_s, bake_cpu = (min(run[i] for run in bake_runs) for i in (0, 1))
    bare_s, bare_cpu = (min(run[i] for run in bare_runs) for i in (0, 1))
    whole_s, whole_cpu = _best(whole_runs)
    plain_s, plain_cpu = _best(plain_runs)
    spread_s, spread_cpu = _best(spread_runs)
    return {"particles": len(cloud), "frames": f"{layout.cols}x{layout.rows}", "tile": cell,
            "atlas": f"{atlas.width}x{atlas.height}", "bake_s": bake_s, "bare_s": bare_s,
            "ratio": bake_s / bare_s, "whole_s": whole_s,
            "whole_ratio": None if whole_s is None else whole_s / bare_s,
            "bake_cpu_s": bake_cpu, "bare_cpu_s": bare_cpu,
            "cpu_ratio": bake_cpu / bare_cpu, "whole_cpu_s": whole_cpu,
            "whole_cpu_ratio": None if whole_cpu is None else whole_cpu / bare_cpu,
            "plain_s": plain_s, "plain_cpu_s": plain_cpu,
            "depth_ratio": None if plain_s is None else whole_s / plain_s,
            "depth_cpu_ratio": None if plain_cpu is None else whole_cpu / plain_cpu,
            "spread_s": spread_s, "spread_cpu_s": spread_cpu,
            "spread_ratio": None if plain_s is None else spread_s / plain_s,
            "spread_cpu_ratio": None if plain_cpu is None else spread_cpu / plain_cpu,
            "repeats": repeats, "files": files,
            "renderer": renderer_info(ctx)["renderer"]}


def _best(runs: list[tuple[float, float]]) -> tuple[float | None, float | None]:
    """The least wall and the least CPU seconds of (wall, CPU) runs; None, None for none."""
    if not runs:
        return None, None
    return min(run[0] for run in runs), min(run[1] for run in runs)


def _check_same_atlas(report: dict, layout, atlas: AtlasLayout, depth: bool) -> None:
    """The timed command must bake the atlas the bare draw fills, with or without the depth
    map (a bake with one measures its reconstruction), or the ratios lie."""
    baked = report["clouds"][0]
    chosen = (baked["cols"], baked["rows"], baked["tile"], baked["atlas"]["w"])
    if chosen != (layout.cols, layout.rows, atlas.cell, atlas.width):
        raise CloudbakeError(f"the timed bake made {chosen[0]}x{chosen[1]} frames of "
                             f"{chosen[2]} px, not those of the bare draw")
    if ("reconstruction" in baked) != depth:
        raise CloudbakeError(f"the timed bake was to be made {'with' if depth else 'without'} "
                             "its depth map")


def _seconds(value: float | None, width: int, digits: int = 3) -> str:
    return f"{'-':>{width}}" if value is None else f"{value:{width}.{digits}f}"


def format_bake_table(rows: list[dict]) -> str:
    lines = [f"bake benchmark on {rows[0]['renderer']}",
             "particles  frames  tile  atlas       bake s   bare s   bake/bare   whole s"
             "  whole/bare   cpu: bake s   bare s   bake/bare   whole s  whole/bare"]
    for row in rows:
        lines.append(
            f"{row['particles']:>9}  {row['frames']:>6}  {row['tile']:>4}  {row['atlas']:<10}"
            f"  {row['bake_s']:7.3f}  {row['bare_s']:7.3f}  {row['ratio']:9.2f}"
            f"  {_seconds(row['whole_s'], 8)}  {_seconds(row['whole_ratio'], 10, 2)}"
            f"  {row['bake_cpu_s']:12.3f}  {row['bare_cpu_s']:7.3f}  {row['cpu_ratio']:10.2f}"
            f"  {_seconds(row['whole_cpu_s'], 8)}  {_seconds(row['whole_cpu_ratio'], 10, 2)}")
    lines.append(f"(best of {rows[0]['repeats']}, bake, bare and whole alternating; bake: light "
                 "pass, upload, frames, read-back; bare: frames; whole: the `cloudbake bake` "
                 "process, timed from outside)")
    depth = [row for row in rows if row.get("plain_s") is not None]
    if depth:
        lines.append("depth map (issue #24: at most 1.25×): the whole process at the defaults "
                     "(depth map on) against the same with --maps none")
        lines.extend(f"{row['particles']:>9}  wall {row['whole_s']:.3f} s against "
                     f"{row['plain_s']:.3f} s = {row['depth_ratio']:.3f}×, CPU "
                     f"{row['whole_cpu_s']:.3f} s against {row['plain_cpu_s']:.3f} s = "
                     f"{row['depth_cpu_ratio']:.3f}×" for row in depth)
        lines.append("depth and spread maps (volumetric parallax, opt-in): --maps depth,spread "
                     "against --maps none")
        lines.extend(f"{row['particles']:>9}  wall {row['spread_s']:.3f} s = "
                     f"{row['spread_ratio']:.3f}×, CPU {row['spread_cpu_s']:.3f} s = "
                     f"{row['spread_cpu_ratio']:.3f}×" for row in depth)
    files = format_files_table(rows)
    return "\n".join(lines + ([files] if files else []))
