"""The text each command prints: every figure of its report, in the line a person reads.

The bake and shade reports are written here by hand; the inspect report is the library's own
for a bundled example, and each of its figures must appear in the text.
"""

from __future__ import annotations

from pathlib import Path

from cloudbake.bake import inspect_stage
from cloudbake.config import BakeOptions
from cloudbake.reporting import (
    format_bake_report,
    format_generate_report,
    format_inspect_report,
    format_shade_report,
)

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _cloud(name: str, clamped: bool = False) -> dict:
    return {"name": name, "particles": 1, "layout": "hemi-octahedral", "cols": 8, "rows": 8,
            "tile": 64, "atlas": {"w": 512, "h": 512}, "angular_coverage_deg": 4.567,
            "clamped": clamped, "zoom_error": 1.5}


def test_bake_report_one_line_per_cloud_then_notes_and_skips():
    report = {"clouds": [_cloud("cumulus"), _cloud("big", clamped=True)],
              "input": {"file": "in.usda"}, "output": "out", "notes": ["no light: sun"],
              "skipped": [{"prim": "/Bad", "reason": "no points"}]}
    lines = format_bake_report(report).splitlines()
    assert lines[0] == "baked 2 cloud(s) from in.usda into out"
    assert lines[1] == ("  cumulus                 1 particle  hemi-octahedral 8×8 frames of "
                        "64 px  atlas 512×512  max gap 4.57°")
    assert lines[2].endswith("max gap 4.57°  (atlas limit: zoom error accepted 1.50×)")
    assert lines[3:] == ["  note: no light: sun", "  skipped /Bad: no points"]


def test_a_packed_bake_names_its_atlas_and_the_halved_clouds():
    report = {"clouds": [_cloud("a"), _cloud("b", clamped=True)], "input": {"file": "f"},
              "output": "o", "packing": {"atlas": {"w": 1024, "h": 512},
                                         "manifest": "atlas.json"}}
    text = format_bake_report(report)
    assert "packed into one 1024×512 atlas (atlas.json;" in text
    assert text.splitlines()[-1].endswith(": b (tile 64 px)")


def test_shade_and_generate_reports():
    shade = {"output": "l.usda", "clouds": [{"prim": "/C", "particles": 2000, "round_trips": 3}],
             "lights": [{}, {}]}
    assert format_shade_report(shade).splitlines() == [
        "wrote l.usda: per-particle colours for 1 cloud(s), 2 light(s)",
        "  /C: 2000 particles, light-pass round trips 3"]
    generated = {"output": "g.usda", "kind": "field", "seed": 7, "particles": 1, "clouds": 3,
                 "lights": 2}
    assert format_generate_report(generated) == ("wrote g.usda: field (seed 7), 1 particle in 3 "
                                                 "cloud(s), 2 light(s)")


def test_inspect_text_carries_every_figure_of_the_report():
    report = inspect_stage(str(EXAMPLES / "two_lights.usda"), BakeOptions())
    text = format_inspect_report(report)
    stage = report["stage"]
    assert f"lights ({len(stage['lights'])}):" in text
    assert f"clouds ({len(stage['clouds'])}):" in text
    for light in stage["lights"]:
        assert light["name"] in text and (light["path"] or "(default sun)") in text
    for cloud, plan in zip(stage["clouds"], report["plans"], strict=True):
        assert f"{cloud['name']:<16} {cloud['path']}" in text
        assert f"frames: {plan['layout']} {plan['cols']}×{plan['rows']}" in text
        assert f"tile: {plan['tile']} px ({plan['content']} px content" in text
        assert f"atlas: {plan['atlas']['w']}×{plan['atlas']['h']}" in text
