"""`cloudbake` commands. Each parses its options, calls one library function, prints.

Exit codes (README, "Commands"): 0 success; 1 bad input or data (CloudbakeError), or a failed
comparison; 2 usage (click's own messages, range and combination checks included); 3
`compare` could not compare; 130 and 143 when SIGINT or SIGTERM stopped the run (nothing is
left behind). With --json every outcome, errors included, is one JSON document on stdout.
"""

from __future__ import annotations

import functools
import json
import logging
import os
import sys

import click
from cloudbake.cli.options import (
    bake_output_options,
    input_options,
    layer_path,
    model_options,
    option,
    option_name,
    output_path,
    overrides,
    planning_options,
    run_options,
)

from cloudbake import __version__, api
from cloudbake.compare import Thresholds
from cloudbake.config import OptionError
from cloudbake.errors import CloudbakeError
from cloudbake.interrupt import Interrupted, interrupted, signals_raise

#: Exit code of a comparison that ran and failed (the same as bad data: README, Commands).
FAILED = 1
#: compare's defaults, written once (compare.Thresholds); None on the command line takes them.
THRESHOLDS = Thresholds()


def _error_document(message: str, exit_code: int, **where) -> str:
    error = {"message": message, **{k: v for k, v in where.items() if v}}
    return json.dumps({"error": error, "exit_code": exit_code}, indent=2, sort_keys=True)


def _exit(message: str, exit_code: int, as_json: bool, **where) -> None:
    click.echo(f"cloudbake: {message}", err=True)
    if as_json:
        click.echo(_error_document(message, exit_code, **where))
    sys.exit(exit_code)


def _command(func):
    """Errors a user can cause become one line on stderr (and a JSON document with --json)
    and an exit code, never a traceback; SIGINT and SIGTERM unwind (removing staged output)
    and exit 130 and 143."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        as_json = bool(kwargs.get("as_json"))
        try:
            with signals_raise():
                return func(*args, **kwargs)
        except CloudbakeError as exc:
            _exit(f"error: {exc}", exc.exit_code, as_json, file=exc.file, prim=exc.prim)
        except Interrupted as exc:
            _exit(f"stopped by {exc}: nothing half-written is left; a previous output is "
                  "kept", exc.exit_code, as_json)
        except OSError as exc:  # a path the user gave that the system refuses
            where = f"{exc.filename}: " if exc.filename else ""
            _exit(f"error: {where}{exc.strerror or exc}", 1, as_json)

    return wrapper


class _Cli(click.Group):
    """Usage errors as click words them; with --json also as one JSON document on stdout."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        argv = list(sys.argv[1:] if args is None else args)
        try:
            result = super().main(argv, prog_name, complete_var, standalone_mode=False,
                                  **extra)
        except click.ClickException as exc:
            exc.show()
            if "--json" in argv:
                click.echo(_error_document(exc.format_message(), exc.exit_code))
            sys.exit(exc.exit_code)
        except click.exceptions.Abort:
            click.echo("cloudbake: stopped", err=True)
            sys.exit(130)
        if not standalone_mode:
            return result
        sys.exit(result if isinstance(result, int) else 0)


def _logging(verbose: int, quiet: bool) -> None:
    level = logging.ERROR if quiet else (logging.DEBUG if verbose > 1 else
                                         logging.INFO if verbose else logging.WARNING)
    logger = logging.getLogger("cloudbake")
    logger.handlers.clear()
    handler = logging.StreamHandler(sys.stderr)  # at call time: the runner's stream in tests
    handler.setFormatter(logging.Formatter("cloudbake: %(message)s"))
    logger.addHandler(handler)
    logger.setLevel(level)
    logger.propagate = False


def _options(config_path: str | None, kw: dict):
    """The bake options; a contradiction among options given here is a usage error."""
    given = overrides(kw)
    try:
        return api.options_from(config_path, given)
    except OptionError as exc:
        section, key = exc.key.split(".")
        if given.get(section, {}).get(key) is not None:
            raise click.BadParameter(exc.message,
                                     param_hint=f"'{option_name(exc.key)}'") from None
        raise CloudbakeError(f"{exc.key}: {exc.message}", file=config_path) from None
    except CloudbakeError as exc:
        if exc.file != "options":  # the config file's own errors: bad input, exit 1
            raise
        # What the config file allows but this command line broke (the file was checked
        # alone first): a usage error, named by its option.
        where, _, why = exc.message.partition(": ")
        key = ".".join(where.split(".")[:2])
        raise click.BadParameter(why, param_hint=f"'{option_name(key)}'") from None


def _emit(report: dict, as_json: bool, quiet: bool, human) -> None:
    if as_json:
        click.echo(json.dumps(report, indent=2, sort_keys=True))
    elif not quiet:
        click.echo(human(report))


@click.group(cls=_Cli, context_settings={"help_option_names": ["-h", "--help"],
                                         "max_content_width": 100})
@click.version_option(__version__, prog_name="cloudbake")
def cli() -> None:
    """Bake Harris–Lastra shaded particle clouds from USD into impostor sprite atlases."""


@cli.command(short_help="Shade and bake every cloud of INPUT into OUT.")
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@option("-o", "--output", "out", required=True, type=click.Path(file_okay=False),
        callback=output_path, help="Output folder (appears whole or not at all).")
@input_options
@planning_options
@model_options
@bake_output_options
@run_options
@_command
def bake(input_path, out, config_path, overwrite, as_json, quiet, verbose, timings, **kw):
    """Read INPUT, shade and bake every cloud, write atlases, manifests and colours to OUT."""
    _logging(verbose, quiet)  # with --json too: warnings and logs go to stderr
    options = _options(config_path, kw)
    report = api.bake(input_path, out, options, overwrite=overwrite, record_timings=timings,
                      show_progress=not (quiet or as_json))
    _emit(report, as_json, quiet, api.format_bake_report)


@cli.command(short_help="The light pass only: per-particle colours as a USD layer.")
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@option("-o", "--output", "out", required=True, type=click.Path(dir_okay=False),
        callback=layer_path, help="The USD layer to write (.usda, .usdc or .usd).")
@input_options
@model_options
@run_options
@_command
def shade(input_path, out, config_path, overwrite, as_json, quiet, verbose, **kw):
    """The light pass only: per-particle colours as a USD layer over INPUT (which it
    sublayers, so the layer opens on its own)."""
    _logging(verbose, quiet)  # with --json too: warnings and logs go to stderr
    options = _options(config_path, kw)
    report = api.shade(input_path, out, options, overwrite=overwrite,
                       show_progress=not (quiet or as_json))
    _emit(report, as_json, quiet, api.format_shade_report)


@cli.command(short_help="What INPUT holds and what a bake would choose, and why.")
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@input_options
@planning_options
@option("--json", "as_json", is_flag=True, help="One JSON document on stdout.")
@option("-v", "--verbose", count=True, help="-vv: what was chosen and why, on stderr.")
@_command
def inspect(input_path, config_path, as_json, verbose, **kw):
    """What INPUT holds (every prim; bad ones under "skipped" with the reason) and what a bake
    would choose (frames, tile) and why."""
    _logging(verbose, False)
    options = _options(config_path, kw)
    report = api.inspect(input_path, options)
    _emit(report, as_json, False, api.format_inspect_report)


@cli.command(short_help="Golden check of bake NEW against REF; exit 0 pass, 1 fail.")
@click.argument("ref", type=click.Path())
@click.argument("new", type=click.Path())
@option("--fail", type=click.FloatRange(min=0), show_default=str(THRESHOLDS.fail),
        help="A pixel fails when a channel differs by more than this (0..1).")
@option("--failpercent", type=click.FloatRange(0, 100),
        show_default=str(THRESHOLDS.failpercent),
        help="The image fails when more than this percentage of pixels fail.")
@option("--hardfail", type=click.FloatRange(min=0), show_default=str(THRESHOLDS.hardfail),
        help="The image fails when any pixel differs by more than this.")
@option("--warn", type=click.FloatRange(min=0), default=None, show_default="2 × --fail",
        help="Warn about pixels over this difference.")
@option("--warnpercent", type=click.FloatRange(0, 100), default=None,
        show_default="--failpercent",
        help="Warn when more than this percentage of pixels warn.")
@option("--diff", "diff_dir", type=click.Path(file_okay=False),
        help="Write amplified difference images (colour and alpha) here.")
@option("--json", "as_json", is_flag=True, help="One JSON document on stdout.")
@_command
def compare(ref, new, fail, failpercent, hardfail, warn, warnpercent, diff_dir, as_json):
    """Golden check: compare bake folder (or image) NEW against REF. Exit 0 pass, 1 fail
    (a missing REF included), 2 usage, 3 could not compare (e.g. a --diff folder that
    cannot be made): never mistaken for a failed comparison."""
    document, table = api.compare(ref, new, fail=fail, failpercent=failpercent,
                                  hardfail=hardfail, warn=warn, warnpercent=warnpercent,
                                  diff_dir=diff_dir, show_progress=not as_json)
    click.echo(json.dumps(document, indent=2, sort_keys=True) if as_json else table)
    sys.exit(0 if document["passed"] else FAILED)


@cli.command(short_help="Write a procedural cloud particle set to a USD stage.")
@click.argument("kind", type=click.Choice([*api.GENERATOR_KINDS, "skybox"]))
@option("-o", "--output", "out", required=True, type=click.Path(), callback=output_path,
        help="The USD stage to write (.usda, .usdc or .usd); for skybox, a folder.")
@option("--seed", type=int, default=0, show_default=True, help="Random seed.")
@option("--particles", type=click.IntRange(1, 10_000_000), default=2000, show_default=True,
        help="Particles in all (a field splits them among its clouds).")
@option("--lights", type=click.IntRange(0, 8), default=1, show_default=True,
        help="DistantLights to add (0: the bake's default sun applies).")
@option("--up-axis", type=click.Choice(["Y", "Z"]), default="Y", show_default=True,
        help="The stage's up axis.")
@option("--meters-per-unit", type=click.FloatRange(min=0, min_open=True), default=1.0,
        show_default=True, help="The stage's metres per unit.")
@run_options
@_command
def generate(kind, out, seed, particles, lights, up_axis, meters_per_unit, overwrite, as_json,
             quiet, verbose):
    """Write a procedural cloud particle set (UsdGeom.Points) to a USD stage, or (skybox)
    the procedural sky's six faces px nx py ny pz nz.tga to a folder."""
    _logging(verbose, quiet)  # with --json too: warnings and logs go to stderr
    if kind == "skybox":
        report = api.generate_skybox(out, overwrite=overwrite)
        _emit(report, as_json, quiet,
              lambda r: f"wrote {r['output']}: skybox faces px nx py ny pz nz (.tga)")
        return
    ctx = click.get_current_context()
    layer_path(ctx, next(p for p in ctx.command.params if p.name == "out"), out)
    report = api.generate(kind, out, seed=seed, particles=particles, lights=lights,
                          up_axis=up_axis, meters_per_unit=meters_per_unit, overwrite=overwrite,
                          show_progress=not (quiet or as_json))
    _emit(report, as_json, quiet, api.format_generate_report)


@cli.command(short_help="Benchmarks: ratios in one run, tables, CSV and a chart.")
@option("-o", "--output", "out", type=click.Path(file_okay=False),
        help="Folder for the CSV files and the chart.")
@option("--light-pass", "light_pass", is_flag=True, help="Only the light-pass benchmark.")
@option("--bake", "bake_bench", is_flag=True, help="Only the bake benchmark.")
@option("--accuracy", is_flag=True, help="Only the speed–accuracy sweep.")
@option("--scale", is_flag=True,
        help="Only time and peak memory as particle and frame counts double.")
@option("--view", "view_bench", is_flag=True,
        help="Only the page's frame rate in headless Chromium (1, 50, 200 clouds).")
@option("--many", is_flag=True,
        help="Only bake-many: 8 assets on 1 and 2 Dask workers vs 8 `bake` processes.")
@option("--quick", is_flag=True,
        help="Reduced benchmarks and sweep (CI, a first look; about a minute).")
@option("--counts", metavar="LIST", show_default="1000,10000,100000",
        help="Particle counts for the light-pass benchmark, e.g. 1000,10000.")
@option("--references", type=click.Path(file_okay=False),
        show_default="the checkout's .cache/references",
        help="Cached path-traced references.")
@option("--flight", is_flag=True, help="Only the runtime's flight benchmark (cloudbake fly).")
@option("--sixway", is_flag=True,
        help="Only the six-way maps: bake time with and without, relit error per route.")
@_command
def bench(out, light_pass, bake_bench, accuracy, scale, many, view_bench, quick, counts,
          references, flight, sixway):
    """Benchmarks: ratios measured in one run, a table on stdout, CSV and a chart in OUT."""
    try:
        parsed = [int(c) for c in counts.split(",")] if counts else None
    except ValueError:
        raise click.BadParameter(f"{counts!r}: expected whole numbers, e.g. 1000,10000",
                                 param_hint="'--counts'") from None
    if parsed is not None and min(parsed) < 1:
        raise click.BadParameter(f"{counts!r}: counts must be ≥ 1", param_hint="'--counts'")
    api.bench(out, light_pass=light_pass, bake=bake_bench, accuracy=accuracy, scale=scale,
              many=many, quick=quick, view=view_bench, sixway=sixway, counts=parsed,
              references=references, echo=click.echo, flight=flight, show_progress=True)


def run() -> None:
    """The `cloudbake` program. After SIGINT or SIGTERM has unwound (staged output removed,
    the message printed), the process ends at once: tearing the interpreter down with a bake's
    GL objects cut short in mid-render could crash it (a SIGSEGV seen twice under heavy load)."""
    try:
        cli()
    except SystemExit as done:
        if interrupted():
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(done.code if isinstance(done.code, int) else 1)
        raise


if __name__ == "__main__":  # python -m cloudbake.cli.main: run the importable copy, which
    from cloudbake.cli.main import run as importable  # fly's module can import in turn

    importable()
else:
    from cloudbake.cli.fly import fly  # registers `fly` (its module needs the above)
    from cloudbake.cli.view import view as _view  # its own module: the page

    from cloudbake.cli import many as _many  # bake-many copies the bake command's options

    cli.add_command(fly)
    cli.add_command(_view)
    cli.add_command(_many.command(bake))
