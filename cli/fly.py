"""`cloudbake fly`: the runtime's command (registered by cli/main.py)."""

from __future__ import annotations

import click
from cloudbake.cli.command import CloudbakeCommand, Run
from cloudbake.cli.options import option, output_folder, overwrite_option, size_option

from cloudbake import api


@click.command(cls=CloudbakeCommand,
               short_help="Fly a camera through the clouds: frames, video, figures.")
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@output_folder
@option("--camera", metavar="PRIM", show_default="the stage's first",
        help="UsdGeom.Camera to fly.")
@option("--path", "path_kind", type=click.Choice(api.FLY_PATHS), default="through",
        show_default=True, help="Generated path when the stage has no camera.")
@option("--frames", type=click.IntRange(min=1), show_default="one per time code, or 120",
        help="Frames to fly.")
@size_option("Frame size in pixels (both even: the video's H.264 needs it).")
@option("--fov", type=click.FloatRange(0.0, 180.0, min_open=True, max_open=True),
        default=60.0, show_default=True, metavar="DEG",
        help="Vertical field of view of a generated path.")
@option("--tolerance", type=click.FloatRange(0.0, min_open=True),
        default=api.FLY_TOLERANCE_DEG, show_default=True, metavar="DEG",
        help="Translation error (parallax angle) that re-renders an impostor.")
@option("--mode", type=click.Choice(api.FLY_MODES), default="dynamic", show_default=True,
        help="How clouds are drawn: dynamic impostors, direct particles, or the baked atlas.")
@option("--skybox", type=click.Path(file_okay=False), metavar="DIR",
        show_default="the procedural sky", help="Six faces px nx py ny pz nz.")
@option("--bake", "bake_dir", type=click.Path(file_okay=False), metavar="DIR",
        show_default="bake into OUT/bake", help="Atlas mode: a `cloudbake bake` output.")
@option("--video/--no-video", default=True, show_default=True, help="Write flight.mp4.")
@option("--check", is_flag=True, help="Also render direct; rms_vs_direct per frame.")
@overwrite_option
def fly(run: Run, input_path, out, camera, path_kind, frames, size, fov, tolerance, mode,
        skybox, bake_dir, video, check, overwrite):
    """Fly a camera through INPUT's clouds; frames, flight.mp4, flight.csv, report.json in OUT."""
    options = api.FlyOptions(mode=mode, frames=frames, size=size, fov=fov, tolerance=tolerance,
                             camera=camera, path=path_kind, skybox=skybox, bake=bake_dir,
                             video=video, check=check)
    report = api.fly(input_path, out, options, overwrite=overwrite, show_progress=run.progress)
    run.emit(report, api.format_fly_report)
