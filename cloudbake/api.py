"""The front door: the library function behind each `cloudbake` command, and the text each
command prints.

Everything the CLI can do is one call here (cli/ calls nothing else of the library), and a
Python pipeline can do the same: `bake`, `shade`, `inspect`, `compare`, `generate`, `fly`,
`view` and `screenshot`, `bake_many`, `bench`. Heavy modules are imported by the function that
needs them, so importing this one stays cheap.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from importlib import import_module
from pathlib import Path
from typing import TYPE_CHECKING

from cloudbake.bench.names import BENCHMARK_NAMES
from cloudbake.config import BakeOptions, load_config, resolve_options
from cloudbake.generate import KINDS as GENERATOR_KINDS
from cloudbake.textures.formats import TEXTURE_NAMES

if TYPE_CHECKING:
    from cloudbake.fly.flight import FlyOptions

#: What only `fly`, `view` and `bake-many` need, imported when first asked for (PEP 562), so a bake
#: never imports fly's renderer or the farm: name → (module, attribute).
_LAZY = {
    "FlyOptions": ("cloudbake.fly.flight", "FlyOptions"),
    "FLY_TOLERANCE_DEG": ("cloudbake.fly.impostor", "DEFAULT_TOLERANCE_DEG"),
    "FLY_PATHS": ("cloudbake.fly.path", "PATHS"),
    "FLY_MODES": ("cloudbake.fly.render", "MODES"),
    "MANY_RECONNECT_S": ("cloudbake.many", "DEFAULT_RECONNECT_S"),
    "MANY_TIMEOUT_S": ("cloudbake.many", "DEFAULT_TIMEOUT_S"),
    "VIEW_TEXTURES": ("cloudbake.view.textures", "VIEW_TEXTURES"),
}


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module, attribute = _LAZY[name]
    value = getattr(import_module(module), attribute)
    globals()[name] = value
    return value


__all__ = [  # noqa: F822  (the _LAZY names are given by __getattr__)
    "GENERATOR_KINDS", "FLY_MODES", "FLY_PATHS", "FLY_TOLERANCE_DEG", "FlyOptions",
    "BENCHMARK_NAMES", "TEXTURE_NAMES", "VIEW_TEXTURES", "MANY_TIMEOUT_S", "MANY_RECONNECT_S",
    "options_from", "bake", "shade", "inspect", "compare", "generate", "generate_skybox", "fly",
    "view", "screenshot", "bake_many", "bench", "benchmarks",
]


def options_from(config_path: str | None, overrides: dict | None = None) -> BakeOptions:
    """Options from an optional TOML file with command-line overrides on top."""
    config = load_config(config_path) if config_path else None
    return resolve_options(config, overrides)


def bake(input_path: str, out: str, options: BakeOptions | None = None, *,
         overwrite: bool = False, record_timings: bool = False,
         show_progress: bool = False) -> dict:
    """Bake every cloud of `input_path` into the folder `out`; the report (also report.json)."""
    from cloudbake.bake import bake_stage

    return bake_stage(input_path, out, options or BakeOptions(), overwrite=overwrite,
                      record_timings=record_timings, show_progress=show_progress)


def shade(input_path: str, out_layer: str, options: BakeOptions | None = None, *,
          overwrite: bool = False, show_progress: bool = False) -> dict:
    """The light pass only: write per-particle colours as a USD layer over `input_path`."""
    from cloudbake.bake import shade_stage

    return shade_stage(input_path, out_layer, options or BakeOptions(), overwrite=overwrite,
                       show_progress=show_progress)


def inspect(input_path: str, options: BakeOptions | None = None) -> dict:
    """What the stage holds and what a bake would choose, before anything is rendered."""
    from cloudbake.bake import inspect_stage

    return inspect_stage(input_path, options or BakeOptions())


def compare(ref: str, new: str, *, fail: float | None = None, failpercent: float | None = None,
            hardfail: float | None = None, warn: float | None = None,
            warnpercent: float | None = None, diff_dir: str | None = None,
            show_progress: bool = False) -> tuple[dict, str]:
    """Golden check of a bake folder (or one image) against a reference.

    A threshold left None takes compare.Thresholds' default (the one place they are written).
    Returns the verdict as a JSON-able document (`passed` says it all) and as a table.
    """
    from cloudbake.compare import Thresholds, compare_paths, format_table, verdict_to_dict
    from cloudbake.errors import CannotCompare
    from cloudbake.output import check_writable_folder
    from cloudbake.progress import ProgressBar

    given = {"fail": fail, "failpercent": failpercent, "hardfail": hardfail, "warn": warn,
             "warnpercent": warnpercent}
    thresholds = Thresholds(**{k: v for k, v in given.items() if v is not None})
    if diff_dir is not None:
        check_writable_folder(diff_dir, CannotCompare)
    bars: list[ProgressBar] = []

    def progress_for(total: int) -> ProgressBar:
        bars.append(ProgressBar(total, "comparing", show_progress))
        return bars[-1]

    try:
        verdict = compare_paths(ref, new, thresholds, diff_dir=diff_dir,
                                progress_for=progress_for)
    except OSError as exc:
        raise CannotCompare(f"cannot compare ({exc.strerror or exc}); nothing was judged",
                            file=exc.filename) from None
    finally:
        for bar in bars:
            bar.close()
    return verdict_to_dict(verdict, thresholds), format_table(verdict, thresholds)


def generate(kind: str, out: str, *, seed: int = 0, particles: int = 2000, lights: int = 1,
             up_axis: str = "Y", meters_per_unit: float = 1.0, overwrite: bool = False,
             show_progress: bool = False) -> dict:
    """Write a procedural cloud stage; a summary of what was written."""
    from cloudbake.generate import generate_stage

    return generate_stage(kind, out, seed=seed, particles=particles, lights=lights,
                          up_axis=up_axis, meters_per_unit=meters_per_unit, overwrite=overwrite,
                          show_progress=show_progress)


def generate_skybox(out: str, *, overwrite: bool = False) -> dict:
    """Write the procedural sky as six TGA faces (README, "Skybox faces")."""
    from cloudbake.sky import generate_skybox as write_skybox

    return write_skybox(out, overwrite=overwrite)


def fly(input_path: str, out: str, options: FlyOptions | None = None, *,
        overwrite: bool = False, show_progress: bool = False) -> dict:
    """Fly a camera through the clouds of `input_path` (README, "Flying through the clouds"):
    frames, flight.mp4, flight.csv and report.json in the folder `out`; the report."""
    from cloudbake.fly.flight import FlyOptions, fly_stage

    return fly_stage(input_path, out, options or FlyOptions(), overwrite=overwrite,
                     show_progress=show_progress)


def view(folder: str, *, port: int = 0, skybox: str | None = None, open_browser: bool = True,
         on_serving: Callable[[dict], None] | None = None,
         echo: Callable[[str], None] = print, wait: Callable[[], None] | None = None,
         eye: Sequence[float] | None = None, target: Sequence[float] | None = None,
         fov: float | None = None, sun: Sequence[float] | None = None,
         texture: str = "png") -> None:
    """Serve the bake `folder` as a three.js page on 127.0.0.1 until interrupted (or `wait`
    returns), drawn from `texture` (png, auto or a --texture format). `on_serving` gets
    {folder, url, port} once it serves; `echo` any notes."""
    from cloudbake.view import app

    app.serve(folder, port=port, skybox=skybox, open_browser=open_browser,
              on_serving=on_serving, echo=echo, wait=wait, eye=eye, target=target, fov=fov,
              sun=sun, texture=texture)


def screenshot(folder: str, out: str, *, eye: Sequence[float], target: Sequence[float],
               size: tuple[int, int] = (1280, 720), fov: float = 60.0,
               skybox: str | None = None, overwrite: bool = False,
               sun: Sequence[float] | None = None, texture: str = "png") -> dict:
    """One view of the bake `folder` rendered by the page in headless Chromium, drawn from
    `texture`, written to `out` (whole or not at all); {file, size, chromium, textures}."""
    from cloudbake.view import app

    return app.screenshot(folder, out, eye=eye, target=target, size=size, fov=fov,
                          skybox=skybox, overwrite=overwrite, sun=sun, texture=texture)


def bake_many(inputs: list[str], outroot: str, **kwargs) -> dict:
    """Bake many assets on Dask distributed, one task per asset (README, "bake-many"); the
    summary (also OUTROOT/summary.json). The keywords are cloudbake.many.bake_many's."""
    from cloudbake.many import bake_many as run

    return run(inputs, outroot, **kwargs)


def benchmarks() -> list[dict]:
    """Every benchmark `bench` can run: {name, summary, by_default}, in running order."""
    from cloudbake.bench.run import BENCHMARKS

    return [{"name": b.name, "summary": b.summary, "by_default": b.by_default}
            for b in BENCHMARKS.values()]


def bench(names: Sequence[str] | None = None, out: str | None = None, *, quick: bool = False,
          counts: list[int] | None = None, references: str | None = None,
          echo: Callable[[str], None] = print, show_progress: bool = False) -> dict:
    """Run the named benchmarks (none named: the default set; `benchmarks()` lists them),
    several at once; tables to `echo`, CSV files and charts to `out`; {name: result}.

    `quick` is the reduced set; `counts` the light-pass benchmark's particle counts;
    `references` the folder of cached path-traced references for the sweep's radiance column.
    """
    from cloudbake.bench.run import BenchRun, run_benchmarks

    run = BenchRun(folder=Path(out) if out else None, quick=quick, counts=counts,
                   references=references, echo=echo, show_progress=show_progress)
    return run_benchmarks(list(names) if names else None, run)


from cloudbake.reporting import (  # noqa: E402  (the text side lives in its own module)
    format_bake_report,
    format_fly_report,
    format_generate_report,
    format_inspect_report,
    format_many_summary,
    format_shade_report,
)

__all__ += ["format_bake_report", "format_fly_report", "format_generate_report",
            "format_inspect_report", "format_many_summary", "format_shade_report"]
