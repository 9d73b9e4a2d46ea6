"""examples/volumetric.toml bakes what its comment says: 8 × 8 frames with the depth and spread
maps, and its report measures volumetric parallax closer than the fixed point."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner
from cloudbake.cli.main import cli

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_the_volumetric_example_bakes_with_spread(tmp_path, validate_outputs):
    out = tmp_path / "hero"
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o", str(out),
                                      "--config", str(EXAMPLES / "volumetric.toml"), "--tile",
                                      "64", "-q"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    report = validate_outputs(out)
    cloud = report["clouds"][0]
    assert (cloud["cols"], cloud["rows"]) == (8, 8)
    names = {p.name for p in (out / "cumulus").iterdir()}
    assert {"spread.exr", "spread.png", "depth.exr"} <= names
    measured = cloud["reconstruction"]
    assert measured["volumetric_alpha_rel_rms"] < measured["parallax_alpha_rel_rms"]
    assert json.loads((out / "cumulus" / "atlas.json").read_text())["cloudbake"]["maps"]["spread"]
