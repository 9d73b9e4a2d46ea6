"""`cloudbake fly`: the runtime's command (registered by cli/main.py)."""

from __future__ import annotations

import click
from cloudbake.cli.main import _command, _emit, _logging
from cloudbake.cli.options import Option, option

from cloudbake.fly.flight import FlyOptions, fly_stage
from cloudbake.fly.path import PATHS
from cloudbake.fly.render import MODES


def _size(_ctx, _param, value: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in value.lower().split("x"))
    except ValueError:
        raise click.BadParameter(f"{value!r} is not WxH, e.g. 1280x720") from None
    return width, height


def _summary(report: dict) -> str:
    means = report["means"]
    line = (f"flew {report['frames']} frames ({report['mode']}, {report['camera']}) into "
            f"{report['output']}: {means['seconds']:.4f} s/frame, "
            f"{report['totals']['updates']} impostor updates")
    if "rms_vs_direct" in report:
        line += f", rms vs direct mean {report['rms_vs_direct']['mean']:.5f}"
    return line


@click.command(short_help="Fly a camera through the clouds: frames, video, figures.")
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out", required=True, type=click.Path(file_okay=False),
              help="Output folder (appears whole or not at all).")
@option("--camera", metavar="PRIM", show_default="the stage's first",
        help="UsdGeom.Camera to fly.")
@click.option("--path", "path_kind", type=click.Choice(PATHS), default="through",
              show_default=True, help="Generated path when the stage has no camera.")
@click.option("--frames", type=click.IntRange(min=1),
              show_default="one per time code, or 120", cls=Option, help="Frames to fly.")
@click.option("--size", callback=_size, default="1280x720", show_default=True, metavar="WxH",
              help="Frame size in pixels.")
@click.option("--fov", type=click.FloatRange(0.0, 180.0, min_open=True, max_open=True),
              default=60.0, show_default=True, metavar="DEG",
              help="Vertical field of view of a generated path.")
@click.option("--tolerance", type=click.FloatRange(0.0, min_open=True), default=0.125,
              show_default=True, metavar="DEG",
              help="Translation error (parallax angle) that re-renders an impostor.")
@click.option("--mode", type=click.Choice(MODES), default="dynamic", show_default=True,
              help="How clouds are drawn: dynamic impostors, direct particles, or the "
              "baked atlas.")
@click.option("--skybox", type=click.Path(file_okay=False), metavar="DIR",
              show_default="the procedural sky", cls=Option,
              help="Six faces px nx py ny pz nz.")
@click.option("--bake", "bake_dir", type=click.Path(file_okay=False), metavar="DIR",
              show_default="bake into OUT/bake", cls=Option,
              help="Atlas mode: a `cloudbake bake` output.")
@click.option("--video/--no-video", default=True, show_default=True, help="Write flight.mp4.")
@click.option("--check", is_flag=True, help="Also render direct; rms_vs_direct per frame.")
@click.option("--overwrite", is_flag=True, help="Replace an existing output.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON on stdout.")
@click.option("-q", "--quiet", is_flag=True, help="Print nothing but errors.")
@_command
def fly(input_path, out, camera, path_kind, frames, size, fov, tolerance, mode, skybox, bake_dir,
        video, check, overwrite, as_json, quiet):
    """Fly a camera through INPUT's clouds; frames, flight.mp4, flight.csv, report.json in OUT."""
    _logging(0, quiet or as_json)
    options = FlyOptions(mode=mode, frames=frames, size=size, fov=fov, tolerance=tolerance,
                         camera=camera, path=path_kind, skybox=skybox, bake=bake_dir, video=video,
                         check=check)
    report = fly_stage(input_path, out, options, overwrite=overwrite,
                       show_progress=not (quiet or as_json))
    _emit(report, as_json, quiet, _summary)
