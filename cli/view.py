"""`cloudbake view`: the bake in a three.js page (or one headless view with --screenshot)."""

from __future__ import annotations

import math

import click
from cloudbake.cli.command import CloudbakeCommand, Run
from cloudbake.cli.options import option, overwrite_option, parse_size

from cloudbake import api


def _vector(ctx, param, value: str | None):
    if value is None:
        return None
    try:
        parts = [float(v) for v in value.split(",")]
    except ValueError:
        parts = []
    if len(parts) != 3:
        raise click.BadParameter(f"{value!r}: expected X,Y,Z", ctx, param)
    return parts


def _sun(ctx, param, value: str | None):
    if value is None:
        return None
    try:
        azimuth, elevation = (float(v) for v in value.split(","))
    except ValueError:
        raise click.BadParameter(f"{value!r}: expected AZ,EL in degrees, e.g. 225,35", ctx,
                                 param) from None
    if not (math.isfinite(azimuth) and -90.0 <= elevation <= 90.0):
        raise click.BadParameter(f"{value!r}: azimuth must be finite and elevation within "
                                 "-90..90 degrees", ctx, param)
    return azimuth, elevation


@click.command(cls=CloudbakeCommand,
               short_help="The bake in a three.js page in the browser (or one headless view).")
@click.argument("out", type=click.Path())
@option("--port", type=click.IntRange(0, 65535), default=0, show_default="a free one",
        help="Port on 127.0.0.1.")
@option("--no-browser", is_flag=True, help="Do not open the default browser.")
@option("--skybox", type=click.Path(), help="Folder of faces px nx py ny pz nz.")
@option("--screenshot", type=click.Path(dir_okay=False),
        help="Render one view in headless Chromium to this file, then exit.")
@overwrite_option
@option("--eye", callback=_vector, help="X,Y,Z of the camera (needed with --screenshot).")
@option("--target", callback=_vector,
        help="X,Y,Z the camera looks at (needed with --screenshot).")
@option("--size", callback=parse_size, default="1280x720", show_default=True, metavar="WxH",
        help="WxH of the screenshot.")
@option("--fov", type=click.FloatRange(1, 179), default=60.0, show_default=True,
        help="Vertical field of view in degrees.")
@option("--sun", callback=_sun, show_default="the bake's own light",
        help="AZ,EL of the first sun in degrees (compass azimuth: 0 north = -Z, 90 east = +X; "
             "elevation above the horizon); only for a bake with six-way maps.")
@option("--texture", type=click.Choice(api.VIEW_TEXTURES), default="png", show_default=True,
        help="What the page draws from: atlas.png (atlas.exr where there is none), one of the "
             "bake's --texture files, or auto (the best of them this browser samples).")
def view(run: Run, out, port, no_browser, skybox, screenshot, overwrite, eye, target, size, fov,
         sun, texture):
    """Fly through the clouds of bake folder OUT (one cloud, several, or --pack) in a browser.

    With --json: the address served (or the screenshot written) as one JSON document."""
    if screenshot:
        if eye is None or target is None:
            raise click.UsageError("--screenshot needs --eye and --target")
        report = api.screenshot(out, screenshot, eye=eye, target=target, size=size, fov=fov,
                                skybox=skybox, overwrite=overwrite, sun=sun, texture=texture)
        run.emit(report, lambda r: f"cloudbake view: wrote {r['file']} (Chromium "
                                   f"{r['chromium']})")
        return

    def serving(address: dict) -> None:
        run.emit(address, lambda a: f"cloudbake view: serving {a['folder']} at {a['url']} "
                                    "(Ctrl-C stops)")

    def note(text: str) -> None:  # on stderr where stdout holds the JSON document
        if not run.quiet:
            click.echo(text, err=run.json)

    api.view(out, port=port, skybox=skybox, open_browser=not no_browser, on_serving=serving,
             echo=note, eye=eye, target=target, fov=fov, sun=sun, texture=texture)
