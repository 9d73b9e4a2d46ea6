"""The speed–accuracy sweep: a tiny sweep, its CSV and chart (its error measures and Pareto front:
tests/test_bench_errors.py)."""

from __future__ import annotations

import csv
import sys
from dataclasses import replace

import numpy as np
import OpenImageIO as oiio
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.preview import resample_linear
from cloudbake.bench import accuracy as acc
from cloudbake.bench import sweep
from cloudbake.bench.chart import DPI, FIGSIZE, write_chart
from cloudbake.bench.run import write_accuracy_csv
from cloudbake.reference.density import resolution_for
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up

#: A sweep small enough for a test (~2 s on llvmpipe) that still has every kind of row.
TINY = sweep.SweepPlan(
    "tiny",
    light=(("light buffer", sweep.LightSetting("exact", 32)),
           ("light buffer", sweep.LightSetting("exact", 64)),
           ("slices K", sweep.LightSetting("slices", 64, 4)),
           ("method", sweep.LightSetting("readback", 64))),
    bake=(("frames", sweep.BakeSetting(4, 32)), ("frames", sweep.BakeSetting(16, 32)),
          ("tile", sweep.BakeSetting(4, 64))),
    particles=150, views=4, display=64, oracle_light_buffer=128, repeats=1, radiance=False,
    parallax=(4,), parallax_tile=64,  # at 16 px of content the tile, not the angle, decides
)
TIME_COLUMNS = {"seconds", "time_ratio", "radiance_seconds"}
_RESULTS: dict[str, sweep.SweepResult] = {}


@pytest.fixture
def tiny(ctx):
    """The tiny sweep, run once for the module (through the ctx fixture's context)."""
    if "tiny" not in _RESULTS:
        _RESULTS["tiny"] = acc.accuracy_sweep(TINY, ctx=ctx)
    return _RESULTS["tiny"]


def _by_setting(result: sweep.SweepResult) -> dict[str, dict]:
    return {row["setting"]: row for row in result.rows}


def test_resample_linear_reproduces_a_linear_ramp():
    source = 8
    x = (np.arange(source) + 0.5) / source
    image = np.broadcast_to((2.0 + 3.0 * x)[None, :, None], (source, source, 1))
    up = resample_linear(image, 32)
    centres = (np.arange(32) + 0.5) / 32
    inside = (centres >= x[0]) & (centres <= x[-1])  # outside the first/last centre: clamped
    assert np.allclose(up[5, inside, 0], 2.0 + 3.0 * centres[inside])
    assert np.allclose(up[:, ~inside & (centres < 0.5), 0], 2.0 + 3.0 * x[0])


def test_one_row_per_setting_and_errors_where_they_must_fall(tiny):
    stages = [row["stage"] for row in tiny.rows]
    assert stages.count("light pass") == len(TINY.light)
    assert stages.count("bake") == len(TINY.bake)
    assert stages.count("eye pass") == 2
    assert stages.count("parallax") == len(TINY.parallax)
    assert stages.count("volumetric") == len(TINY.parallax)
    rows = _by_setting(tiny)
    # Exact and readback equal the recurrence at their own L; slices miss in-slice shadows.
    assert rows["exact L64"]["light_max_rel_same_L"] < TOL.light_pass_rtol
    assert rows["readback L64"]["light_max_rel_same_L"] < TOL.light_pass_rtol
    assert rows["slices K4 L64"]["light_max_rel_same_L"] > 1e-3
    # Against the finest oracle a finer buffer is closer, and slices add their own error.
    assert rows["exact L64"]["light_rel_rms"] < rows["exact L32"]["light_rel_rms"]
    assert rows["slices K4 L64"]["light_rel_rms"] > rows["exact L64"]["light_rel_rms"]
    # More frames: a closer impostor at random views, in colour and in alpha.
    assert rows["N16 t32"]["recon_rel_rms"] < rows["N4 t32"]["recon_rel_rms"]
    assert rows["N16 t32"]["alpha_mean_abs"] < rows["N4 t32"]["alpha_mean_abs"]
    # Parallax: closer than the plain blend of the same frames, in alpha and in colour.
    for n in TINY.parallax:
        parallax, plain = rows[f"N{n} t64 parallax"], rows[f"N{n} t64"]
        assert parallax["alpha_rel_rms"] < plain["alpha_rel_rms"]
        assert parallax["recon_rel_rms"] < plain["recon_rel_rms"]
        # Volumetric: closer again (the spread map of the same frames, marched).
        volume = rows[f"N{n} t64 volumetric"]
        assert volume["alpha_rel_rms"] < parallax["alpha_rel_rms"]
        assert volume["recon_rel_rms"] < parallax["recon_rel_rms"]
    assert any(n.startswith("parallax: frames for alpha") and "volumetric" in n
               for n in tiny.notes)
    # A bigger tile: a closer frame where the runtime shows one frame alone.
    assert rows["N4 t64"]["frame_rel_rms"] < rows["N4 t32"]["frame_rel_rms"]
    for row in tiny.rows:
        if row["stage"] == "eye pass":  # the direct render agrees with the numpy oracle
            assert row["alpha_max_abs"] < TOL.eye_pass_atol, row
        assert row["seconds"] > 0 and np.isfinite(row["time_ratio"])
    assert any(n.startswith("radiance not measured") for n in tiny.notes)


def test_csv_has_the_columns_in_order_and_finite_errors(tiny, tmp_path):
    path = write_accuracy_csv(tmp_path / "accuracy.csv", tiny)
    with path.open(newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        assert tuple(reader.fieldnames) == sweep.COLUMNS
        rows = list(reader)
    assert [r["setting"] for r in rows] == [r["setting"] for r in tiny.rows]
    wanted = {"light pass": ["light_rel_rms", "light_max_rel_same_L"],
              "bake": ["recon_rel_rms", "frame_rel_rms", "alpha_mean_abs", "alpha_max_abs",
                       "alpha_rel_rms"],
              "parallax": ["recon_rel_rms", "alpha_rel_rms", "alpha_mean_abs", "alpha_max_abs"],
              "volumetric": ["recon_rel_rms", "alpha_rel_rms", "alpha_mean_abs",
                             "alpha_max_abs"],
              "eye pass": ["alpha_mean_abs", "alpha_max_abs"]}
    for row in rows:
        for column in wanted[row["stage"]]:
            assert np.isfinite(float(row[column])), (row["setting"], column)
        assert row["radiance_rel_rms_scaled"] == ""  # no references in this plan


def test_errors_do_not_change_between_runs(tiny, ctx, tmp_path):
    again = acc.accuracy_sweep(TINY, ctx=ctx)
    first = write_accuracy_csv(tmp_path / "a.csv", tiny).read_text().splitlines()
    second = write_accuracy_csv(tmp_path / "b.csv", again).read_text().splitlines()
    header = first[0].split(",")
    keep = [i for i, c in enumerate(header) if c not in TIME_COLUMNS]

    def untimed(lines):
        return [[cells[i] for i in keep] for cells in csv.reader(lines)]

    assert untimed(first) == untimed(second)


def test_chart_is_a_png_oiio_reads(tiny, tmp_path):
    pytest.importorskip("matplotlib", reason="matplotlib absent: chart not checked "
                        "(pip install cloudbake[chart])")
    path = write_chart(tiny, tmp_path / "accuracy.png")
    image = oiio.ImageInput.open(str(path))
    assert image is not None, oiio.geterror()
    spec = image.spec()
    image.close()
    assert (spec.width, spec.height) == (int(FIGSIZE[0] * DPI), int(FIGSIZE[1] * DPI))
    assert spec.nchannels in (3, 4)
    assert path.stat().st_size < 150_000


def test_no_matplotlib_means_no_chart(tiny, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import now raises ImportError
    assert write_chart(tiny, tmp_path / "accuracy.png") is None
    assert not (tmp_path / "accuracy.png").exists()


def test_missing_references_are_named_with_the_command_that_renders_them(tmp_path):
    from cloudbake.reference import cache as refs

    found, why = refs.cached_references(tmp_path)
    assert found == [] and f"render_references.py --cache {tmp_path}" in why
    # A damaged file where the first view is cached is reported, not raised.
    cloud, lights, params = refs.reference_inputs()
    view = refs.reference_set()[0]
    direction = np.asarray(view.direction) / np.linalg.norm(view.direction)
    path = refs.cache_path(cloud, lights, params, direction, frame_up(direction), view.size,
                           view.spp, cache_dir=tmp_path,
                           **refs.view_options(view, resolution_for(cloud)))
    path.write_bytes(b"not an image")
    found, why = refs.cached_references(tmp_path)
    assert found == [] and "unreadable" in why


def test_radiance_against_the_cached_path_tracer(ctx):
    from cloudbake.reference import cache as refs

    _, why = refs.cached_references()
    if why:
        print(f"skipped: {why}")
        pytest.skip(f"no cached path-traced references: {why}")
    plan = sweep.SweepPlan("radiance", light=(("light buffer", sweep.LightSetting("exact", 64)),),
                         bake=(), particles=60, views=1, display=16,
                         oracle_light_buffer=64, repeats=1)
    result = acc.accuracy_sweep(plan, ctx=ctx)
    rows = _by_setting(result)
    light, model = rows["exact L64"], rows["harris, phase HG g0.85"]
    for row in (light, model):
        for column in ("radiance_rel_rms", "radiance_rel_rms_scaled",
                       "radiance_rel_rms_view_scaled", "pt_alpha_mean_abs"):
            assert np.isfinite(row[column]) and row[column] >= 0.0
        # One exposure for all views cannot beat an exposure per view, nor lose to none.
        assert row["radiance_rel_rms_view_scaled"] <= row["radiance_rel_rms_scaled"] + TOL.float64
        assert row["radiance_rel_rms_scaled"] <= row["radiance_rel_rms"] + TOL.float64
    # The path tracer's film alpha is a Monte Carlo estimate of the same kernels' alpha.
    assert light["pt_alpha_mean_abs"] < 0.02


def test_cli_bench_accuracy_quick_writes_csv_and_says_why_radiance_is_empty(ctx, tmp_path,
                                                                          monkeypatch):
    import cloudbake.bench.run as run

    # The real --quick takes a minute: too slow here. An empty cache stands for CI's.
    monkeypatch.setattr(run, "QUICK", replace(TINY, radiance=True))
    out, empty = tmp_path / "out", tmp_path / "no-references"
    empty.mkdir()
    result = CliRunner().invoke(cli, ["bench", "--accuracy", "--quick", "-o", str(out),
                                      "--references", str(empty)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert "radiance not measured" in result.output and "not in" in result.output
    with (out / "accuracy.csv").open(newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(TINY.light) + len(TINY.bake) + 2 * len(TINY.parallax) + 2
    assert not (out / "light_pass.csv").exists()  # --accuracy alone runs only the sweep
