"""The speed–accuracy chart from a result written here by hand: a PNG of the stated size, the
same bytes for the same result, drawn with panels left empty (the sweep's own chart:
tests/test_bench_accuracy.py)."""

from __future__ import annotations

import OpenImageIO as oiio

from cloudbake.bench.chart import DPI, FIGSIZE, write_chart
from cloudbake.bench.sweep import COLUMNS, SweepResult


def _row(stage: str, setting: str, **values) -> dict:
    return {**dict.fromkeys(COLUMNS), "stage": stage, "setting": setting, **values}


RESULT = SweepResult(rows=[
    _row("light pass", "exact L64", method="exact", seconds=0.01, light_rel_rms=1e-6),
    _row("light pass", "slices K4 L64", method="slices", seconds=0.002, light_rel_rms=0.05),
    _row("bake", "N4 t32", knob="frames", seconds=0.1, recon_rel_rms=0.2, frame_rel_rms=0.01,
         alpha_mean_abs=1e-3),
    _row("bake", "N16 t32", knob="frames", seconds=0.8, recon_rel_rms=0.05, frame_rel_rms=0.01,
         alpha_mean_abs=1e-3),
], notes=["radiance not measured (a test)", "light: against the oracle"])


def test_the_chart_is_a_png_of_its_stated_size_and_the_same_bytes_twice(tmp_path):
    first = write_chart(RESULT, tmp_path / "a.png", subtitle="a test")
    second = write_chart(RESULT, tmp_path / "b.png", subtitle="a test")
    assert first == tmp_path / "a.png"
    image = oiio.ImageInput.open(str(first))
    try:
        spec = image.spec()
        assert (spec.width, spec.height) == (round(FIGSIZE[0] * DPI), round(FIGSIZE[1] * DPI))
    finally:
        image.close()
    assert first.read_bytes() == second.read_bytes()
