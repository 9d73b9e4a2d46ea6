"""The `cloudbake` command line through click's runner: commands, outputs, exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli
from pxr import Usd, UsdGeom

from cloudbake import __version__

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
#: Small bakes: the tests check structure, not resolution.
SMALL = ["--frames", "4", "--tile", "64"]


def run(*args: str):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def test_help_and_version():
    result = run("--help")
    assert result.exit_code == 0
    for command in ("bake", "shade", "inspect", "compare", "generate", "bench"):
        assert command in result.output
        sub = run(command, "--help")
        assert sub.exit_code == 0 and "Usage" in sub.output, command
    assert run("--version").output.strip().endswith(__version__)


@pytest.mark.parametrize("kind", ["cumulus", "stratus", "field"])
def test_generate_writes_points_with_widths(tmp_path, kind):
    out = tmp_path / f"{kind}.usda"
    result = run("generate", kind, "-o", out, "--seed", 3, "--particles", 300, "--lights", 2)
    assert result.exit_code == 0, result.output
    stage = Usd.Stage.Open(str(out))
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    points = [UsdGeom.Points(p) for p in stage.Traverse() if p.IsA(UsdGeom.Points)]
    assert points and sum(len(p.GetPointsAttr().Get()) for p in points) == 300
    for p in points:
        assert len(p.GetWidthsAttr().Get()) == len(p.GetPointsAttr().Get())
    assert sum(1 for p in stage.Traverse() if p.GetTypeName() == "DistantLight") == 2
    again = tmp_path / "again.usda"
    run("generate", kind, "-o", again, "--seed", 3, "--particles", 300, "--lights", 2)
    assert again.read_bytes() == out.read_bytes()


def test_generate_refuses_to_overwrite(tmp_path):
    out = tmp_path / "c.usda"
    out.write_text("mine")
    result = run("generate", "cumulus", "-o", out)
    assert result.exit_code == 1 and "--overwrite" in result.output
    assert out.read_text() == "mine"


def test_bake_writes_every_output(tmp_path, validate_outputs):
    out = tmp_path / "out"
    result = run("bake", EXAMPLES / "two_lights.usda", "-o", out, *SMALL, "-q")
    assert result.exit_code == 0, result.output
    assert result.output == ""  # --quiet
    report = validate_outputs(out)
    assert [c["name"] for c in report["clouds"]] == ["cumulus_west", "cumulus_east"]
    assert len(report["lights"]) == 2 and report["input"]["up_axis"] == "Z"
    assert all(c["cols"] == 4 and c["tile"] == 64 for c in report["clouds"])


def test_bake_json_is_one_document_on_stdout(tmp_path):
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o",
                                      str(tmp_path / "o"), *SMALL, "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["clouds"][0]["particles"] == 2000
    assert "timings" in report and report["timings"]["total"] > 0


def test_config_file_and_command_line(tmp_path):
    config = tmp_path / "bake.toml"
    config.write_text('[bake]\nframes = 3\ntile = 32\nformat = ["png"]\n'
                      '[model]\nphase = "isotropic"\n')
    out = tmp_path / "o"
    result = run("bake", EXAMPLES / "cumulus.usda", "-o", out, "--config", config,
                 "--tile", 64, "-q")
    assert result.exit_code == 0, result.output
    report = json.loads((out / "report.json").read_text())
    cloud = report["clouds"][0]
    assert (cloud["cols"], cloud["tile"]) == (3, 64)  # frames from the file, tile from the CLI
    assert report["settings"]["model"]["phase"] == "isotropic"
    assert not (out / "cumulus" / "atlas.exr").exists() and (out / "cumulus" / "atlas.png").exists()


def test_shade_writes_a_layer_over_the_input(tmp_path):
    layer = tmp_path / "shaded.usda"
    result = run("shade", EXAMPLES / "cumulus.usda", "-o", layer)
    assert result.exit_code == 0, result.output
    stage = Usd.Stage.Open(str(layer))  # alone: it sublayers its input
    prim = stage.GetPrimAtPath("/World/cumulus")
    assert UsdGeom.Points(prim).GetPointsAttr().Get() is not None  # the input's points
    api = UsdGeom.PrimvarsAPI(prim)
    n = len(UsdGeom.Points(prim).GetPointsAttr().Get())
    assert len(api.GetPrimvar("cloudbake:lit:sun").Get()) == n
    assert len(api.GetPrimvar("displayColor").Get()) == n
    assert str(tmp_path) not in layer.read_text()  # no absolute paths


def test_inspect_shows_the_choices(tmp_path):
    result = run("inspect", EXAMPLES / "two_lights.usda")
    assert result.exit_code == 0, result.output
    for text in ("cumulus_west", "cumulus_east", "evening", "16×16", "256 px", "up axis Z"):
        assert text in result.output, text
    doc = json.loads(run("inspect", EXAMPLES / "cumulus.usda", "--json").output)
    plan = doc["plans"][0]
    assert plan["cols"] == 16 and plan["angular_coverage_deg"] <= plan["angle_tolerance_deg"]


@pytest.mark.parametrize(
    ("make_input", "message"),
    [
        (lambda d: d / "absent.usda", "absent.usda"),
        (lambda d: _write(d / "text.usda", "this is not USD"), "text.usda"),
        (lambda d: _write(d / "empty.usda", '#usda 1.0\ndef Xform "World" {}\n'), "Points"),
    ],
    ids=["missing", "not-usd", "no-points"],
)
def test_bad_input_is_one_line_and_exit_1(tmp_path, make_input, message):
    path = make_input(tmp_path)
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["bake", str(path), "-o", str(out)])
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in result.stderr
    assert not out.exists()
    assert not any(p.name.startswith(".out") for p in tmp_path.iterdir())


def test_bad_option_value_and_unwritable_output(tmp_path):
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o",
                                      str(tmp_path / "o"), "--supersample", "0"])
    assert result.exit_code == 2 and "Invalid value for '--supersample'" in result.stderr
    assert not (tmp_path / "o").exists()
    (tmp_path / "file").write_text("not a folder")
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o",
                                      str(tmp_path / "file" / "dir")])
    assert result.exit_code == 1 and "parent folder" in result.stderr
    assert run("bake", EXAMPLES / "cumulus.usda").exit_code == 2  # click usage: no -o
    assert CliRunner().invoke(cli, ["bake", "x.usda", "-o", "o", "--alpha", "x"]).exit_code == 2


def test_existing_output_is_kept(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o", str(out)])
    assert result.exit_code == 1 and "--overwrite" in result.stderr
    assert (out / "keep.txt").read_text() == "mine"


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
