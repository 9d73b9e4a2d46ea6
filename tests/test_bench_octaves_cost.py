"""What `--model octaves` costs: a tiny real run's rows, and the table a person reads."""

from __future__ import annotations

from cloudbake.bench.octaves_cost import bench_octaves, format_octaves_table
from cloudbake.shading.model import MODELS


def test_a_tiny_run_has_harris_then_every_k_with_ratios_to_harris():
    rows = bench_octaves(particles=200, ks=(1, 2), repeats=2)
    assert [(r["model"], r["octaves"]) for r in rows] == [
        ("harris", 1), ("octaves", 1), ("octaves", 2), ("chords", MODELS["octaves"]["octaves"])]
    assert rows[0]["ratio"] == 1.0  # harris against itself, round by round
    for row in rows:
        assert 0.0 < row["best"] <= row["seconds"] and row["ratio"] > 0.0


def test_the_table_marks_the_default_k():
    default_k = MODELS["octaves"]["octaves"]
    rows = [{"model": "harris", "octaves": 1, "seconds": 0.01, "best": 0.009, "ratio": 1.0},
            {"model": "octaves", "octaves": default_k, "seconds": 0.03, "best": 0.025,
             "ratio": 2.987}]
    lines = format_octaves_table(rows, particles=200, repeats=3).splitlines()
    assert lines[0].startswith("light pass, 200 particles (generator cumulus), 3 interleaved")
    assert lines[2].split() == ["harris", "1", "0.0100", "0.0090", "1.00"]
    assert lines[3].split()[:5] == ["octaves", str(default_k), "0.0300", "0.0250", "2.99"]
    assert lines[3].endswith("(default K)") and "(default K)" not in lines[2]
