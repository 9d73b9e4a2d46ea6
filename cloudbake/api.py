"""The library functions behind each `cloudbake` command, and the text they print.

Everything the CLI can do is one call here; the CLI only parses options and prints.
"""

from __future__ import annotations

from collections.abc import Callable

from cloudbake.config import BakeOptions, load_config, resolve_options
from cloudbake.generate import KINDS as GENERATOR_KINDS

__all__ = [
    "GENERATOR_KINDS", "options_from", "bake", "shade", "inspect", "compare", "generate", "bench",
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


def bench(out: str | None, *, light_pass: bool = False, bake: bool = False,
          accuracy: bool = False, scale: bool = False, many: bool = False, quick: bool = False,
          view: bool = False, sixway: bool = False, counts: list[int] | None = None,
          references: str | None = None, echo: Callable[[str], None] = print,
          flight: bool = False, show_progress: bool = False) -> dict:
    """Run the benchmarks (all when none is named); tables to `echo`, CSV and charts to `out`.

    `accuracy` is the speed–accuracy sweep (accuracy.csv, accuracy.png); `scale` time and peak
    memory as the particle and frame counts double (scale.csv); `many` bake-many against
    sequential `cloudbake bake` processes (many.csv; only when named); `quick` the reduced
    set; `references` the folder of cached path-traced references for its radiance column.
    """
    from cloudbake.bench.run import run_benchmarks

    return run_benchmarks(out, light_pass=light_pass, bake=bake, accuracy=accuracy,
                          scale=scale, many=many, quick=quick, view=view, sixway=sixway,
                          counts=counts, references=references, echo=echo, flight=flight,
                          show_progress=show_progress)


from cloudbake.reporting import (  # noqa: E402  (the text side lives in its own module)
    format_bake_report,
    format_generate_report,
    format_inspect_report,
    format_shade_report,
)

__all__ += ["format_bake_report", "format_generate_report",
            "format_inspect_report", "format_shade_report"]
