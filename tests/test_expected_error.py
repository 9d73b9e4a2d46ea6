"""inspect's expected reconstruction error (cloudbake/expected_error.py): the shipped table
read log–log at the chosen grid, labelled expected, and the table is what the bench measures."""

import math
from pathlib import Path

import pytest

from cloudbake import api
from cloudbake.expected_error import COLUMNS, expected_reconstruction, interpolate, load_table
from cloudbake.reporting import format_inspect_report

CUMULUS = Path(__file__).resolve().parent.parent / "examples" / "cumulus.usda"


def test_interpolate_is_log_log_between_the_straddling_points_and_never_extrapolates():
    points = [(16, 0.1), (4, 0.4), (24, 0.05)]
    assert interpolate(points, 4) == pytest.approx(0.4)
    assert interpolate(points, 8) == pytest.approx(0.2)  # a power law through (4, .4), (16, .1)
    assert interpolate(points, 16) == pytest.approx(0.1)
    t = math.log(20 / 16) / math.log(24 / 16)
    assert interpolate(points, 20) == pytest.approx(0.1 * (0.05 / 0.1) ** t)
    assert interpolate(points, 3) is None and interpolate(points, 25) is None


def test_at_a_measured_grid_the_entry_is_the_table_row_for_every_reference_cloud():
    table = load_table()
    entry = expected_reconstruction("hemi-octahedral", "amplify", 8, 8, table["tile"])
    assert entry["expected"] is True and "not measured on this cloud" in entry["note"]
    assert "tile_note" not in entry and entry["frames"] == 8
    assert set(entry["clouds"]) == set(table["clouds"]) and len(entry["clouds"]) >= 2
    for kind, record in table["clouds"].items():
        row = next(r for r in record["rows"] if r["frames"] == 8)
        assert entry["clouds"][kind] == {c: round(row[c], 3) for c in COLUMNS}


def test_no_figure_is_quoted_where_nothing_was_measured():
    assert "why" in expected_reconstruction("latlong", "amplify", 15, 8, 128)
    assert "why" in expected_reconstruction("hemi-octahedral", "unity", 8, 8, 128)
    assert "why" in expected_reconstruction("hemi-octahedral", "amplify", 2, 2, 128)
    assert "why" in expected_reconstruction("hemi-octahedral", "amplify", 32, 32, 128)
    assert "clouds" not in expected_reconstruction("hemi-octahedral", "amplify", 32, 32, 128)
    assert "tile_note" in expected_reconstruction("hemi-octahedral", "amplify", 12, 12, 256)


def test_inspect_quotes_it_and_says_it_is_expected_not_measured():
    report = api.inspect(str(CUMULUS))
    entry = report["plans"][0]["expected_reconstruction"]
    n = report["plans"][0]["cols"]
    assert entry["frames"] == n
    text = format_inspect_report(report)
    assert f"expected error at {n}×{n}" in text and "expected, not measured on this cloud" in text


@pytest.mark.slow
def test_the_shipped_table_is_what_the_bench_measures(ctx):
    # The oracle is the measurement itself, run again: a stale table fails here.
    from cloudbake.bench.expected import cloud_rows
    from cloudbake.generate import generate

    clouds, lights = generate("cumulus", 0, 2000)
    measured = cloud_rows(ctx, clouds[0], lights, frames=(8,))[0]
    shipped = next(r for r in load_table()["clouds"]["cumulus"]["rows"] if r["frames"] == 8)
    assert measured == pytest.approx(shipped, abs=1e-4)


def test_the_readme_table_is_the_shipped_table():
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    clouds = load_table()["clouds"]
    columns = (("cumulus", "colour"), ("cumulus", "alpha"), ("stratus", "alpha"),
               ("field", "alpha"))
    for n in (4, 8, 16, 24):
        line = next(x for x in readme.splitlines() if x.startswith(f"| {n}×{n} | ")
                    and x.count("→") == 4)
        cells = [c.strip() for c in line.strip("| ").split("|")[1:]]
        for (kind, what), cell in zip(columns, cells, strict=True):
            row = next(r for r in clouds[kind]["rows"] if r["frames"] == n)
            plain, parallax = (float(v) for v in cell.split("→"))
            assert (plain, parallax) == pytest.approx(
                (row[f"{what}_plain"], row[f"{what}_parallax"]), abs=5.1e-4), (n, kind, what)


def test_the_readme_volumetric_table_is_the_shipped_table():
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Volumetric parallax", 1)[1].split("\n## ", 1)[0]
    clouds = load_table()["clouds"]
    columns = (("cumulus", "colour"), ("cumulus", "alpha"), ("stratus", "alpha"),
               ("field", "alpha"))
    for n in (4, 8, 16, 24):
        line = next(x for x in section.splitlines() if x.startswith(f"| {n}×{n} | "))
        cells = [c.strip().replace("*", "") for c in line.strip("| ").split("|")[1:]]
        for (kind, what), cell in zip(columns, cells, strict=True):
            row = next(r for r in clouds[kind]["rows"] if r["frames"] == n)
            parallax, volume = (float(v) for v in cell.split("→"))
            assert (parallax, volume) == pytest.approx(
                (row[f"{what}_parallax"], row[f"{what}_volumetric"]), abs=5.1e-4), (n, kind, what)
