"""`cloudbake bench`: the benchmarks, each a ratio measured in one run (README, "Benchmarks")."""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cloudbake.bench.sweep import COLUMNS, FULL, QUICK, SweepPlan, SweepResult
from cloudbake.progress import Progress, ProgressBar

HELD_OUT_NOTE = (
    "radiance (held out): every model's eye pass vs Mitsuba 3 volpath (HG g = 0.85, albedo 0.9, "
    "no sky) on the held-out clouds of tests/references (field member, wisp; 2 suns, 5 views "
    "each, 48 px); relative RMS at 24 px, no exposure fitted; the octave constants were fitted "
    "on the other clouds only")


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
    if plan.held_out:  # every model on the committed references' held-out third
        from cloudbake.bench.radiance_report import chart_rows, judged_models, markdown_table
        from cloudbake.bench.radiance_report import measure as measure_models

        _, summary = measure_models(shared_context(), judged_models())
        echo(markdown_table(summary))
        result.rows.extend(chart_rows(summary, COLUMNS))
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


def run_benchmarks(out: str | None, *, light_pass: bool = False, bake: bool = False,
                   accuracy: bool = False, scale: bool = False, many: bool = False,
                   quick: bool = False, view: bool = False, sixway: bool = False,
                   counts: list[int] | None = None,
                   references: str | Path | None = None, plan: SweepPlan | None = None,
                   echo: Callable[[str], None] = print, flight: bool = False,
                   show_progress: bool = False) -> dict:
    """Run the chosen benchmarks (all when none is chosen); tables to `echo`, CSV to `out`.

    `plan` overrides the sweep (FULL, or QUICK with `quick`); `references` is the folder of
    cached path-traced references (default: the source checkout's .cache/references).
    """
    if flight:  # only on request: it renders 1280x720 frames for minutes
        return {"flight": run_flight(folder_for(out), quick=quick, echo=echo,
                                     show_progress=show_progress)}
    everything = not (light_pass or bake or accuracy or scale or many or view or sixway)
    folder = Path(out) if out else None
    if folder:
        folder.mkdir(parents=True, exist_ok=True)
    # bake or everything counts twice: the bake benchmark and the textures beside it.
    chosen_stages = sum(bool(x) for x in (light_pass or everything, bake or everything,
                                          bake or everything, scale or everything, many,
                                          view, sixway, accuracy or everything))
    bar = ProgressBar(chosen_stages, "benchmarks", show_progress)
    try:
        return _run_chosen(folder, everything, bar, light_pass=light_pass, bake=bake,
                           accuracy=accuracy, scale=scale, many=many, quick=quick, view=view,
                           sixway=sixway, counts=counts, references=references, plan=plan,
                           echo=echo)
    finally:
        bar.close()


def _run_chosen(folder: Path | None, everything: bool, progress: Progress, *, light_pass: bool,
                bake: bool, accuracy: bool, scale: bool, many: bool, quick: bool, view: bool,
                sixway: bool, counts: list[int] | None, references: str | Path | None,
                plan: SweepPlan | None, echo: Callable[[str], None]) -> dict:
    """The benchmarks run_benchmarks chose, one after another; progress(1) after each."""
    results: dict = {}
    if sixway:  # only when asked for: two full-size bakes and two six-way routes
        results["sixway"] = run_sixway(folder, quick=quick, echo=echo)
        progress(1)
    def record(name: str, rows: list[dict], table: str, kept: object = None) -> None:
        """One benchmark's table to `echo`, its rows (or `kept`) to results, NAME.csv."""
        echo(table)
        results[name] = rows if kept is None else kept
        if folder:
            _write_csv(folder / f"{name}.csv", rows)
        progress(1)

    if light_pass or everything:
        from cloudbake.bench.light_pass import bench_light_pass, format_table

        rows = bench_light_pass(counts or ([1000, 10000] if quick else [1000, 10000, 100000]))
        record("light_pass", rows, format_table(rows))
    if bake or everything:
        from cloudbake.bench.bake import bench_bake, format_bake_table

        rows = [bench_bake(particles=n) for n in ((2000,) if quick else (10_000, 100_000))]
        record("bake", rows, format_bake_table(rows))
        _run_textures(record, quick, echo)
    if scale or everything:
        from cloudbake.bench.scale import bench_scale, format_scale_table

        rows = (bench_scale((10_000, 20_000, 40_000), (4, 8), 10_000) if quick
                else bench_scale())
        record("scale", rows, format_scale_table(rows))
    if many:  # only when asked: it needs the 'many' extra and bakes 8 assets 6 times
        from cloudbake.bench.many import bench_many, format_many_table

        row = bench_many(quick=quick)
        record("many", [row], format_many_table(row), kept=row)
    if view:  # only when asked: it needs Chromium (cloudbake.view.browser)
        from cloudbake.bench.view import bench_view, format_view_table

        rows = bench_view()
        record("view", rows, format_view_table(rows))
    if accuracy or everything:
        chosen_plan = plan or (QUICK if quick else FULL)
        results["accuracy"] = run_accuracy(folder, chosen_plan, references=references,
                                           echo=echo)
        progress(1)
    return results


def _run_textures(record: Callable, quick: bool, echo: Callable[[str], None]) -> None:
    """The texture formats on the bundled examples, when their encoders are installed."""
    from cloudbake.bench.textures import BENCH_EXAMPLES, bench_textures, format_textures_table
    from cloudbake.errors import CloudbakeError
    from cloudbake.textures.formats import FORMATS, require_encoder

    try:
        for name in ("dds-bc7", "ktx2-astc", "ktx2-uastc"):
            require_encoder(FORMATS[name])
    except CloudbakeError as exc:
        echo(f"textures: skipped ({exc})")
        return
    # --quick: BC7 of the cumulus alone (UASTC's 4096² encode takes minutes).
    rows = (bench_textures(BENCH_EXAMPLES[:1], ("dds-bc7",)) if quick
            else bench_textures(BENCH_EXAMPLES))
    record("textures", rows, format_textures_table(rows))


def folder_for(out: str | None) -> Path | None:
    folder = Path(out) if out else None
    if folder:
        folder.mkdir(parents=True, exist_ok=True)
    return folder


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
