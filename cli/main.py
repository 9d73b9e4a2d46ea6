"""`cloudbake` commands. Each parses its options, calls one function of cloudbake.api, prints.

Every command has one shape (cli/command.py): --json, -q, -v, exit codes, signals.
"""

from __future__ import annotations

import os
import sys

import click
from cloudbake.cli.command import CloudbakeGroup, Run
from cloudbake.cli.options import (
    bake_options,
    bake_output_options,
    input_options,
    layer_path,
    model_options,
    option,
    output_folder,
    output_path,
    overwrite_option,
    planning_options,
)

from cloudbake import __version__, api
from cloudbake.compare import Thresholds
from cloudbake.interrupt import exits_at_once

#: Exit code of a comparison that ran and failed (the same as bad data: README, Commands).
FAILED = 1
#: compare's defaults, written once (compare.Thresholds); None on the command line takes them.
THRESHOLDS = Thresholds()


def input_argument(func):
    """INPUT: the USD stage that `bake`, `shade` and `inspect` read."""
    return click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))(func)


@click.group(cls=CloudbakeGroup, context_settings={"help_option_names": ["-h", "--help"],
                                                   "max_content_width": 100})
@click.version_option(__version__, prog_name="cloudbake")
def cli() -> None:
    """Bake Harris–Lastra shaded particle clouds from USD into impostor sprite atlases."""


@cli.command(short_help="Shade and bake every cloud of INPUT into OUT.")
@input_argument
@output_folder
@input_options
@planning_options
@model_options
@bake_output_options
@overwrite_option
def bake(run: Run, input_path, out, config_path, overwrite, timings, **kw):
    """Read INPUT, shade and bake every cloud, write atlases, manifests and colours to OUT."""
    report = api.bake(input_path, out, bake_options(config_path, kw), overwrite=overwrite,
                      record_timings=timings, show_progress=run.progress)
    run.emit(report, api.format_bake_report)


@cli.command(short_help="The light pass only: per-particle colours as a USD layer.")
@input_argument
@option("-o", "--output", "out", required=True, type=click.Path(dir_okay=False),
        callback=layer_path, help="The USD layer to write (.usda, .usdc or .usd).")
@input_options
@model_options
@overwrite_option
def shade(run: Run, input_path, out, config_path, overwrite, **kw):
    """The light pass only: per-particle colours as a USD layer over INPUT (which it
    sublayers, so the layer opens on its own)."""
    report = api.shade(input_path, out, bake_options(config_path, kw), overwrite=overwrite,
                       show_progress=run.progress)
    run.emit(report, api.format_shade_report)


@cli.command(short_help="What INPUT holds and what a bake would choose, and why.")
@input_argument
@input_options
@planning_options
def inspect(run: Run, input_path, config_path, **kw):
    """What INPUT holds (every prim; bad ones under "skipped" with the reason) and what a bake
    would choose (frames, tile) and why."""
    run.emit(api.inspect(input_path, bake_options(config_path, kw)), api.format_inspect_report)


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
def compare(run: Run, ref, new, fail, failpercent, hardfail, warn, warnpercent, diff_dir):
    """Golden check: compare bake folder (or image) NEW against REF. Exit 0 pass, 1 fail
    (a missing REF included), 2 usage, 3 could not compare (e.g. a --diff folder that
    cannot be made): never mistaken for a failed comparison."""
    document, table = api.compare(ref, new, fail=fail, failpercent=failpercent,
                                  hardfail=hardfail, warn=warn, warnpercent=warnpercent,
                                  diff_dir=diff_dir, show_progress=run.progress)
    run.emit(document, lambda _document: table)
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
@overwrite_option
def generate(run: Run, kind, out, seed, particles, lights, up_axis, meters_per_unit, overwrite):
    """Write a procedural cloud particle set (UsdGeom.Points) to a USD stage, or (skybox)
    the procedural sky's six faces px nx py ny pz nz.tga to a folder."""
    if kind == "skybox":
        report = api.generate_skybox(out, overwrite=overwrite)
        run.emit(report, lambda r: f"wrote {r['output']}: skybox faces px nx py ny pz nz (.tga)")
        return
    ctx = click.get_current_context()
    layer_path(ctx, next(p for p in ctx.command.params if p.name == "out"), out)
    report = api.generate(kind, out, seed=seed, particles=particles, lights=lights,
                          up_axis=up_axis, meters_per_unit=meters_per_unit, overwrite=overwrite,
                          show_progress=run.progress)
    run.emit(report, api.format_generate_report)


#: The benchmark flags of earlier releases, each the name of one benchmark.
_BENCH_FLAGS = {"light_pass": "light-pass", "bake_bench": "bake", "accuracy": "accuracy",
                "scale": "scale", "view_bench": "view", "many": "many", "flight": "flight",
                "sixway": "sixway"}


def _counts(ctx, param, value: str | None) -> list[int] | None:
    if value is None:
        return None
    try:
        parsed = [int(c) for c in value.split(",")]
    except ValueError:
        raise click.BadParameter(f"{value!r}: expected whole numbers, e.g. 1000,10000", ctx,
                                 param) from None
    if min(parsed) < 1:
        raise click.BadParameter(f"{value!r}: counts must be ≥ 1", ctx, param)
    return parsed


@cli.command(short_help="Benchmarks: ratios in one run, tables, CSV and a chart.")
@click.argument("names", nargs=-1, metavar="[NAME]...",
                type=click.Choice(list(api.BENCHMARK_NAMES)))
@option("--list", "list_them", is_flag=True, help="List the benchmarks and exit.")
@option("-o", "--output", "out", type=click.Path(file_okay=False), callback=output_path,
        help="Folder for the CSV files and the chart.")
@option("--light-pass", "light_pass", is_flag=True, help="The light-pass benchmark.")
@option("--bake", "bake_bench", is_flag=True, help="The bake benchmark.")
@option("--accuracy", is_flag=True, help="The speed–accuracy sweep.")
@option("--scale", is_flag=True, help="Time and peak memory as particle and frame counts double.")
@option("--view", "view_bench", is_flag=True,
        help="The page's frame rate in headless Chromium (1, 50, 200 clouds).")
@option("--many", is_flag=True,
        help="bake-many: 8 assets on 1 and 2 Dask workers vs 8 `bake` processes.")
@option("--flight", is_flag=True, help="The runtime's flight benchmark (cloudbake fly).")
@option("--sixway", is_flag=True,
        help="The six-way maps: bake time with and without, relit error per route.")
@option("--quick", is_flag=True,
        help="Reduced benchmarks and sweep (CI, a first look; about a minute).")
@option("--counts", metavar="LIST", callback=_counts, show_default="1000,10000,100000",
        help="Particle counts for the light-pass benchmark, e.g. 1000,10000.")
@option("--references", type=click.Path(file_okay=False),
        show_default="the checkout's .cache/references",
        help="Cached path-traced references.")
def bench(run: Run, names, list_them, out, quick, counts, references, **flags):
    """Benchmarks: ratios measured in one run, a table on stdout, CSV and a chart in OUT.

    NAME... (or the flags) choose which run, several at once; none: light-pass, bake, scale
    and accuracy. --list names them all."""
    if list_them:
        listing = api.benchmarks()
        run.emit({"benchmarks": listing}, lambda d: "\n".join(
            f"{b['name']:<11} {'(default) ' if b['by_default'] else ''}{b['summary']}"
            for b in d["benchmarks"]))
        return
    chosen = list(names) + [name for flag, name in _BENCH_FLAGS.items() if flags[flag]]
    echo = (lambda _text: None) if run.json or run.quiet else click.echo
    results = api.bench(chosen or None, out, quick=quick, counts=counts, references=references,
                        echo=echo, show_progress=run.progress)
    if run.json:
        run.emit({"benchmarks": sorted(results), "output": out}, str)


def run() -> None:
    """The `cloudbake` program. After SIGINT or SIGTERM has unwound (staged output removed,
    the message printed), a process that made a GL context ends at once: tearing the
    interpreter down with a bake's GL objects cut short in mid-render could crash it (a
    SIGSEGV seen twice under heavy load). Others (bake-many's) exit normally."""
    try:
        cli()
    except SystemExit as done:
        if exits_at_once():
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(done.code if isinstance(done.code, int) else 1)
        raise


if __name__ == "__main__":  # python -m cloudbake.cli.main: run the importable copy, which
    from cloudbake.cli.main import run as importable  # fly's module can import in turn

    importable()
else:
    def _fly() -> click.Command:
        from cloudbake.cli.fly import fly

        return fly

    def _view() -> click.Command:
        from cloudbake.cli.view import view

        return view

    def _bake_many() -> click.Command:
        from cloudbake.cli import many  # bake-many copies the bake command's options

        return many.command(bake)

    cli.lazy_commands.update({"fly": _fly, "view": _view, "bake-many": _bake_many})
