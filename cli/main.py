"""`cloudbake` commands. Each parses its options, calls one library function, prints.

Exit codes (spec/product.md): 0 success, 1 bad input or data (CloudbakeError), 2 usage (click).
"""

from __future__ import annotations

import functools
import json
import logging
import sys

import click

from cloudbake import __version__, api
from cloudbake.errors import CloudbakeError


def _fail_cleanly(func):
    """Turn CloudbakeError into one line on stderr and exit code 1 (never a traceback)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except CloudbakeError as exc:
            click.echo(f"cloudbake: error: {exc}", err=True)
            sys.exit(1)

    return wrapper


def _frames(value: str | None):
    if value is None or value == "auto":
        return value
    try:
        if "x" in value:
            cols, rows = (int(v) for v in value.lower().split("x"))
            return [cols, rows]
        return int(value)
    except ValueError:
        raise click.BadParameter(f"{value!r}: expected N, COLSxROWS or auto") from None


def _tile(value: str | None):
    if value is None or value == "auto":
        return value
    try:
        return int(value)
    except ValueError:
        raise click.BadParameter(f"{value!r}: expected a size in pixels or auto") from None


def _formats(value: str | None):
    if value is None:
        return None
    return [v.strip() for v in value.split(",") if v.strip()]


def _logging(verbose: int, quiet: bool) -> None:
    level = logging.WARNING if quiet else (logging.DEBUG if verbose > 1 else
                                            logging.INFO if verbose else logging.WARNING)
    logging.basicConfig(level=level, format="cloudbake: %(message)s", stream=sys.stderr)


def model_options(func):
    """The shading options `bake` and `shade` share."""
    options = [
        click.option("--config", "config_path", type=click.Path(dir_okay=False),
                     help="A bake.toml; every option can live there; the command line wins."),
        click.option("--prim", "prims", multiple=True, metavar="PATH",
                     help="Bake only the clouds under this prim path (repeatable)."),
        click.option("--time", "time_code", type=float, metavar="CODE",
                     help="Time code to read (default: the stage's default time)."),
        click.option("--method", type=click.Choice(["exact", "readback", "slices"]),
                     help="Light-pass method (default exact)."),
        click.option("--model", "model_name",
                     type=click.Choice(["harris", "calibrated", "octaves"]),
                     help="harris: the paper (default); calibrated: fitted to the path tracer; "
                          "octaves: multiple scattering by octaves, fitted to it."),
        click.option("--octaves", type=click.IntRange(min=1), metavar="K",
                     help="Octaves of --model octaves (default: the fitted K)."),
        click.option("--phase", type=click.Choice(["rayleigh", "isotropic", "henyey-greenstein"]),
                     help="Phase function of the eye pass (default rayleigh)."),
        click.option("--g", "hg_g", type=float, help="Henyey–Greenstein asymmetry g."),
        click.option("--attenuation/--no-attenuation", default=None,
                     help="Self-shadowing in the light pass (default on)."),
        click.option("--light-buffer", type=int, metavar="PX",
                     help="Light-buffer size L (L×L texels)."),
        click.option("--default-radius", type=float, metavar="M",
                     help="Particle radius where a prim has no widths."),
        click.option("--overwrite", is_flag=True, help="Replace an existing output."),
        click.option("--json", "as_json", is_flag=True,
                     help="Print one JSON document (the report) on stdout; logs go to stderr."),
        click.option("-q", "--quiet", is_flag=True, help="Print nothing but errors."),
        click.option("-v", "--verbose", count=True, help="More detail on stderr (-vv: debug)."),
    ]
    for option in reversed(options):
        func = option(func)
    return func


def _overrides(kw: dict) -> dict:
    return {
        "bake": {
            "prims": list(kw.get("prims") or []) or None,
            "time": kw.get("time_code"),
            "method": kw.get("method"),
            "default_radius": kw.get("default_radius"),
            "layout": kw.get("layout"),
            "convention": kw.get("convention"),
            "frames": _frames(kw.get("frames")),
            "tile": _tile(kw.get("tile")),
            "angle_tolerance": kw.get("angle_tolerance"),
            "max_atlas": kw.get("max_atlas"),
            "supersample": kw.get("supersample"),
            "format": _formats(kw.get("formats")),
            "alpha": kw.get("alpha"),
            "pack": True if kw.get("pack") else None,
        },
        "view": {
            "near_distance": kw.get("near_distance"),
            "screen_height": kw.get("screen_height"),
            "fov": kw.get("fov"),
        },
        "model": {
            "model": kw.get("model_name"),
            "phase": kw.get("phase"),
            "g": kw.get("hg_g"),
            "attenuation": kw.get("attenuation"),
            "light_buffer": kw.get("light_buffer"),
            "octaves": kw.get("octaves"),
        },
    }


def _emit(report: dict, as_json: bool, quiet: bool, human) -> None:
    if as_json:
        click.echo(json.dumps(report, indent=2, sort_keys=True))
    elif not quiet:
        click.echo(human(report))


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="cloudbake")
def cli() -> None:
    """Bake Harris–Lastra shaded particle clouds from USD into impostor sprite atlases."""


@cli.command()
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out", required=True, type=click.Path(file_okay=False),
              help="Output folder (appears whole or not at all).")
@click.option("--layout", type=click.Choice(["hemi-octahedral", "octahedral", "latlong",
                                             "explicit"]), help="Frame layout.")
@click.option("--convention", help="Axis convention of the octahedral maps (see README).")
@click.option("--frames", help="N (N×N frames), COLSxROWS (latlong) or auto (default).")
@click.option("--tile", help="Tile size in pixels, or auto (default: Harris's zoom rule).")
@click.option("--angle-tolerance", type=float, metavar="DEG",
              help="Largest angle from any view to its nearest frame (frames auto).")
@click.option("--max-atlas", type=int, metavar="PX", help="Atlas size limit (default 8192).")
@click.option("--supersample", type=int, metavar="K", help="Render at K× and filter down.")
@click.option("--near-distance", type=float, metavar="M",
              help="Nearest viewing distance (default: 8 bounding radii).")
@click.option("--screen-height", type=int, metavar="PX", help="Screen height (default 1080).")
@click.option("--fov", type=float, metavar="DEG", help="Vertical field of view (default 60).")
@click.option("--format", "formats", metavar="LIST", help="png,exr (default both).")
@click.option("--alpha", type=click.Choice(["straight", "premultiplied"]),
              help="Alpha of atlas.png (default straight; the EXR is always premultiplied).")
@click.option("--pack", is_flag=True, help="All clouds' frames in one atlas and one manifest.")
@click.option("--timings", is_flag=True,
              help="Record wall-clock timings in report.json (makes it differ run to run).")
@model_options
@_fail_cleanly
def bake(input_path, out, config_path, overwrite, as_json, quiet, verbose, timings, **kw):
    """Read INPUT, shade and bake every cloud, write atlases, manifests and colours to OUT."""
    _logging(verbose, quiet or as_json)
    options = api.options_from(config_path, _overrides(kw))
    report = api.bake(input_path, out, options, overwrite=overwrite, record_timings=timings,
                      show_progress=not (quiet or as_json))
    _emit(report, as_json, quiet, api.format_bake_report)


@cli.command()
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out", required=True, type=click.Path(dir_okay=False),
              help="The USD layer to write (e.g. shaded.usda).")
@model_options
@_fail_cleanly
def shade(input_path, out, config_path, overwrite, as_json, quiet, verbose, **kw):
    """The light pass only: per-particle colours as a USD layer over INPUT."""
    _logging(verbose, quiet or as_json)
    options = api.options_from(config_path, _overrides(kw))
    report = api.shade(input_path, out, options, overwrite=overwrite)
    _emit(report, as_json, quiet, api.format_shade_report)


@cli.command()
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@click.option("--config", "config_path", type=click.Path(dir_okay=False), help="A bake.toml.")
@click.option("--prim", "prims", multiple=True, metavar="PATH", help="Only under this path.")
@click.option("--time", "time_code", type=float, metavar="CODE", help="Time code to read.")
@click.option("--layout", type=click.Choice(["hemi-octahedral", "octahedral", "latlong",
                                             "explicit"]))
@click.option("--frames", help="N, COLSxROWS or auto.")
@click.option("--tile", help="Pixels or auto.")
@click.option("--angle-tolerance", type=float, metavar="DEG")
@click.option("--max-atlas", type=int, metavar="PX")
@click.option("--near-distance", type=float, metavar="M")
@click.option("--screen-height", type=int, metavar="PX")
@click.option("--fov", type=float, metavar="DEG")
@click.option("--pack", is_flag=True, help="Show the tiles and regions of one packed atlas.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@_fail_cleanly
def inspect(input_path, config_path, as_json, **kw):
    """What INPUT holds, and what a bake would choose (frames, tile) and why."""
    options = api.options_from(config_path, _overrides(kw))
    report = api.inspect(input_path, options)
    _emit(report, as_json, False, api.format_inspect_report)


@cli.command()
@click.argument("ref", type=click.Path())
@click.argument("new", type=click.Path())
@click.option("--fail", type=click.FloatRange(min=0), default=0.004, show_default=True,
              help="A pixel fails when a channel differs by more than this (0..1).")
@click.option("--failpercent", type=click.FloatRange(0, 100), default=0.02, show_default=True,
              help="The image fails when more than this percentage of pixels fail.")
@click.option("--hardfail", type=click.FloatRange(min=0), default=0.012, show_default=True,
              help="The image fails when any pixel differs by more than this.")
@click.option("--warn", type=click.FloatRange(min=0), default=None,
              help="Warn about pixels over this difference (default: 2 × --fail).")
@click.option("--warnpercent", type=click.FloatRange(0, 100), default=None,
              help="Warn when more than this percentage of pixels warn (default: --failpercent).")
@click.option("--diff", "diff_dir", type=click.Path(file_okay=False),
              help="Write amplified difference images (colour and alpha) here.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@_fail_cleanly
def compare(ref, new, fail, failpercent, hardfail, warn, warnpercent, diff_dir, as_json):
    """Golden check: compare bake folder (or image) NEW against REF. Exit 0 pass, 1 fail."""
    document, table = api.compare(ref, new, fail=fail, failpercent=failpercent,
                                  hardfail=hardfail, warn=warn, warnpercent=warnpercent,
                                  diff_dir=diff_dir)
    click.echo(json.dumps(document, indent=2, sort_keys=True) if as_json else table)
    sys.exit(0 if document["passed"] else 1)


@cli.command()
@click.argument("kind", type=click.Choice(api.GENERATOR_KINDS))
@click.option("-o", "--output", "out", required=True, type=click.Path(dir_okay=False),
              help="The USD stage to write (.usda, .usdc).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--particles", type=click.IntRange(1, 10_000_000), default=2000, show_default=True,
              help="Particles in all (a field splits them among its clouds).")
@click.option("--lights", type=click.IntRange(0, 8), default=1, show_default=True,
              help="DistantLights to add (0: the bake's default sun applies).")
@click.option("--up-axis", type=click.Choice(["Y", "Z"]), default="Y", show_default=True)
@click.option("--meters-per-unit", type=float, default=1.0, show_default=True)
@click.option("--overwrite", is_flag=True, help="Replace an existing file.")
@_fail_cleanly
def generate(kind, out, seed, particles, lights, up_axis, meters_per_unit, overwrite):
    """Write a procedural cloud particle set (UsdGeom.Points) to a USD stage."""
    report = api.generate(kind, out, seed=seed, particles=particles, lights=lights,
                          up_axis=up_axis, meters_per_unit=meters_per_unit, overwrite=overwrite)
    click.echo(api.format_generate_report(report))


@cli.command()
@click.option("-o", "--output", "out", type=click.Path(file_okay=False),
              help="Folder for the CSV files and the chart.")
@click.option("--light-pass", "light_pass", is_flag=True, help="Only the light-pass benchmark.")
@click.option("--bake", "bake_bench", is_flag=True, help="Only the bake benchmark.")
@click.option("--accuracy", is_flag=True, help="Only the speed–accuracy sweep.")
@click.option("--scale", is_flag=True,
              help="Only time and peak memory as particle and frame counts double.")
@click.option("--quick", is_flag=True,
              help="Reduced benchmarks and sweep (CI, a first look; about a minute).")
@click.option("--counts", help="Particle counts for the light-pass benchmark, e.g. 1000,10000.")
@click.option("--references", type=click.Path(file_okay=False),
              help="Cached path-traced references (default: the checkout's .cache/references).")
@click.option("--flight", is_flag=True, help="Only the runtime's flight benchmark (cloudbake fly).")
@_fail_cleanly
def bench(out, light_pass, bake_bench, accuracy, scale, quick, counts, references, flight):
    """Benchmarks: ratios measured in one run, a table on stdout, CSV and a chart in OUT."""
    parsed = [int(c) for c in counts.split(",")] if counts else None
    api.bench(out, light_pass=light_pass, bake=bake_bench, accuracy=accuracy, scale=scale,
              quick=quick, counts=parsed, references=references, echo=click.echo, flight=flight)


from cloudbake.cli.fly import fly  # noqa: E402 - registers `fly` (its module needs the above)

cli.add_command(fly)

if __name__ == "__main__":
    cli()
