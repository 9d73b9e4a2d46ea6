"""`cloudbake bench`: the registry of benchmarks, each a ratio measured in one run (README,
"Benchmarks"), and the runner that runs the ones named."""

from __future__ import annotations

import csv
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cloudbake.bench.sweep import COLUMNS, FULL, QUICK, SweepPlan, SweepResult
from cloudbake.errors import CloudbakeError
from cloudbake.progress import ProgressBar

HELD_OUT_NOTE = (
    "radiance (cross-validated by cloud): every model's eye pass vs Mitsuba 3 volpath (HG g = "
    "0.85, albedo 0.9, no sky) on the views tests/references_wide/crossval.json lists (both "
    "reference sets, 4 folds by cloud), each rendered with the constants fitted on the other "
    "folds only; relative RMS as baked at 24 px, no exposure fitted, the mean over folds; "
    "light pass: mean seconds per held-out cloud and sun")


def _write_csv(path: Path, rows: list[dict], columns: tuple[str, ...] | None = None) -> None:
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns or rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def _cell(column: str, value):
    """CSV text: empty for no value; errors to 6 significant digits, so reruns match exactly."""
    if value is None:
        return ""
    if isinstance(value, float):
        timed = column in ("seconds", "time_ratio", "radiance_seconds")
        return f"{value:.4f}" if timed else f"{value:.6g}"
    return value


def write_accuracy_csv(path: str | Path, result: SweepResult) -> Path:
    """One row per setting, columns in accuracy.COLUMNS order (rows in the plan's order)."""
    rows = [{c: _cell(c, row[c]) for c in COLUMNS} for row in result.rows]
    _write_csv(Path(path), rows, COLUMNS)
    return Path(path)


def run_accuracy(folder: Path | None, plan: SweepPlan, *, references: str | Path | None = None,
                 echo: Callable[[str], None] = print) -> SweepResult:
    """The sweep, its table to `echo`, and accuracy.csv plus accuracy.png in `folder`."""
    from cloudbake.bench.accuracy import accuracy_sweep, format_accuracy_table
    from cloudbake.gl.context import renderer_info, shared_context

    result = accuracy_sweep(plan, cache_dir=references)
    echo(format_accuracy_table(result))
    if plan.held_out:  # every model on the cross-validation's held-out views
        from cloudbake.bench.crossval import fold_means
        from cloudbake.bench.crossval_report import (
            RECORD,
            chart_rows,
            cross_validated_rows,
            figures_table,
        )

        rows = cross_validated_rows(shared_context())
        if rows is None:
            result.notes.append(f"radiance not cross-validated: no {RECORD} (run "
                                "benchmarks/crossval.py)")
        else:
            echo(figures_table(fold_means(rows)))
            result.rows.extend(chart_rows(rows, COLUMNS))
            result.notes.append(HELD_OUT_NOTE)
    if folder:
        from cloudbake.bench.chart import MISSING_CHART, write_chart

        echo(f"wrote {write_accuracy_csv(folder / 'accuracy.csv', result)}")
        renderer = renderer_info(shared_context())["renderer"]
        chart = write_chart(result, folder / "accuracy.png",
                            subtitle=f"{renderer}; times are one run's best of {plan.repeats}")
        echo(f"wrote {chart}" if chart else f"no chart: {MISSING_CHART}")
    return result


def run_sixway(folder: Path | None, *, quick: bool = False,
               echo: Callable[[str], None] = print) -> dict:
    """The six-way benchmark (bench/sixway.py): its table to `echo`, sixway.csv in `folder`."""
    from cloudbake.bench.sixway import (
        bench_sixway_errors,
        bench_sixway_time,
        check_fast_tolerance,
        format_sixway_table,
    )

    timing = None if quick else bench_sixway_time()
    errors = bench_sixway_errors(particles=2000 if quick else 10_000)
    echo(format_sixway_table(timing, errors))
    if folder:
        rows = [{"route": r, "maps_s": errors["seconds"][r], "mean_rms": float(np.mean(v)),
                 "max_rms": float(np.max(v)), "suns": errors["suns"]}
                for r, v in errors["errors"].items()]
        _write_csv(folder / "sixway.csv", rows)
        if timing:
            _write_csv(folder / "sixway_time.csv", [timing])
    check_fast_tolerance(errors)
    return {"time": timing, "errors": errors}


def _textures(run: BenchRun) -> list[dict] | None:
    """The texture formats on the bundled examples (bench --bake), when their encoders are
    installed (the `textures` extra); None, saying why, when they are not."""
    from cloudbake.bench.textures import BENCH_EXAMPLES, bench_textures, format_textures_table
    from cloudbake.textures.formats import FORMATS, require_encoder

    try:
        for name in ("dds-bc7", "ktx2-astc", "ktx2-uastc"):
            require_encoder(FORMATS[name])
    except CloudbakeError as exc:
        run.echo(f"textures: skipped ({exc})")
        return None
    # --quick: BC7 of the cumulus alone (UASTC's 4096² encode takes minutes).
    rows = (bench_textures(BENCH_EXAMPLES[:1], ("dds-bc7",)) if run.quick
            else bench_textures(BENCH_EXAMPLES))
    return run.table("textures", rows, format_textures_table(rows))


def run_flight(folder: Path | None, *, quick: bool = False,
               echo: Callable[[str], None] = print, show_progress: bool = False) -> dict:
    """bench_flight's table to `echo`; flight.csv, flight_sweep.csv, flight.png in `folder`."""
    from cloudbake.bench.flight import bench_flight
    from cloudbake.bench.flight_report import format_flight_table, write_flight_chart

    result = (bench_flight(clouds=20, particles=200, frames=40, step_m=16.0, speeds=(4.0, 16.0),
                           show_progress=show_progress) if quick
              else bench_flight(show_progress=show_progress))
    echo(format_flight_table(result))
    if folder:
        _write_csv(folder / "flight.csv", result["modes"])
        _write_csv(folder / "flight_sweep.csv", result["sweep"])
        _write_csv(folder / "flight_speeds.csv", result["speeds"])
        chart = write_flight_chart(result, folder / "flight.png")
        echo(f"wrote {folder / 'flight.csv'}, {folder / 'flight_sweep.csv'}, "
             f"{folder / 'flight_speeds.csv'}"
             + (f", {chart}" if chart else " (no chart: matplotlib missing)"))
    return result


@dataclass(frozen=True)
class BenchRun:
    """What every benchmark is given: where its CSV goes and how much of it to run."""

    folder: Path | None = None
    quick: bool = False
    counts: list[int] | None = None  #: the light-pass benchmark's particle counts
    references: str | Path | None = None  #: cached path-traced references (the sweep)
    plan: SweepPlan | None = None  #: the sweep's plan; None: FULL, or QUICK with `quick`
    echo: Callable[[str], None] = print
    show_progress: bool = False

    def table(self, name: str, rows: list[dict], table: str) -> list[dict]:
        """One benchmark's table to `echo` and its rows to NAME.csv; the rows."""
        self.echo(table)
        if self.folder:
            _write_csv(self.folder / f"{name}.csv", rows)
        return rows


def _light_pass(run: BenchRun) -> list[dict]:
    from cloudbake.bench.light_pass import bench_light_pass, format_table

    rows = bench_light_pass(run.counts or ([1000, 10000] if run.quick
                                           else [1000, 10000, 100000]))
    return run.table("light_pass", rows, format_table(rows))


def _bake(run: BenchRun) -> dict:
    from cloudbake.bench.bake import bench_bake, format_bake_table

    rows = [bench_bake(particles=n) for n in ((2000,) if run.quick else (10_000, 100_000))]
    run.table("bake", rows, format_bake_table(rows))
    return {"bake": rows, "textures": _textures(run)}


def _scale(run: BenchRun) -> list[dict]:
    from cloudbake.bench.scale import bench_scale, format_scale_table

    rows = (bench_scale((10_000, 20_000, 40_000), (4, 8), 10_000) if run.quick
            else bench_scale())
    return run.table("scale", rows, format_scale_table(rows))


def _many(run: BenchRun) -> dict:
    from cloudbake.bench.many import bench_many, format_many_table

    row = bench_many(quick=run.quick)
    run.table("many", [row], format_many_table(row))
    return row


def _view(run: BenchRun) -> list[dict]:
    from cloudbake.bench.view import bench_view, format_view_table

    rows = bench_view()
    return run.table("view", rows, format_view_table(rows))


def _accuracy(run: BenchRun) -> SweepResult:
    return run_accuracy(run.folder, run.plan or (QUICK if run.quick else FULL),
                        references=run.references, echo=run.echo)


@dataclass(frozen=True)
class Benchmark:
    """One benchmark of `cloudbake bench`: its name, what it measures, whether it runs when
    none is named, and its runner."""

    name: str
    summary: str
    by_default: bool
    run: Callable[[BenchRun], object]


#: Every benchmark, in the order they run (README, "Benchmarks").
BENCHMARKS: dict[str, Benchmark] = {b.name: b for b in (
    Benchmark("light-pass", "light pass: exact vs the readback baseline at 1k, 10k, 100k "
              "particles", True, _light_pass),
    Benchmark("bake", "bake vs a bare draw of the same particles; the whole process; the files "
              "of a rendered atlas; each texture format's quality and cost", True, _bake),
    Benchmark("scale", "time and peak memory as particle and frame counts double", True,
              _scale),
    Benchmark("accuracy", "the speed–accuracy sweep and its chart", True, _accuracy),
    Benchmark("sixway", "six-way maps: bake time with and without, relit error per route",
              False, lambda run: run_sixway(run.folder, quick=run.quick, echo=run.echo)),
    Benchmark("many", "bake-many: 8 assets on 1 and 2 Dask workers vs 8 `bake` processes "
              "(needs the 'many' extra)", False, _many),
    Benchmark("view", "the page's frame rate in headless Chromium (1, 50, 200 clouds)", False,
              _view),
    Benchmark("flight", "the runtime's flight (cloudbake fly): every mode against direct",
              False, lambda run: run_flight(run.folder, quick=run.quick, echo=run.echo,
                                            show_progress=run.show_progress)),
)}


def run_benchmarks(names: list[str] | None = None, run: BenchRun | None = None) -> dict:
    """The named benchmarks (the default set when none is named), in the registry's order;
    {name: result}. A name not in BENCHMARKS is a CloudbakeError listing the known ones."""
    run = run or BenchRun()
    unknown = sorted(set(names or ()) - set(BENCHMARKS))
    if unknown:
        raise CloudbakeError(f"no benchmark named {', '.join(unknown)} (known: "
                             f"{', '.join(BENCHMARKS)})")
    chosen = [b for b in BENCHMARKS.values() if (b.name in names if names else b.by_default)]
    if run.folder:
        run.folder.mkdir(parents=True, exist_ok=True)
    results: dict = {}
    bar = ProgressBar(len(chosen), "benchmarks", run.show_progress)
    try:
        for benchmark in chosen:
            results[benchmark.name] = benchmark.run(run)
            bar(1)
    finally:
        bar.close()
    return results
