"""The CLI's contract under real use (issue 17): a user's files are never lost, usage errors
exit 2 in click's words, bad input is one line and exit 1, never a traceback."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli
from pxr import Usd, UsdGeom

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SMALL = ["--frames", "2", "--tile", "32"]


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def no_traceback(result) -> None:
    assert "Traceback" not in result.output and result.exc_info[0] is SystemExit, result.output


# --- 1. --overwrite never deletes what cloudbake did not write -----------------------------

def test_overwrite_refuses_the_folder_holding_the_input(tmp_path):
    clouds = tmp_path / "clouds"
    clouds.mkdir()
    source = shutil.copy(EXAMPLES / "cumulus.usda", clouds / "a.usda")
    before = Path(source).read_bytes()
    result = invoke("bake", source, "-o", clouds, "--overwrite", *SMALL)
    assert result.exit_code == 1, result.output
    assert "holds the input" in result.stderr and "new or empty folder" in result.stderr
    assert Path(source).read_bytes() == before
    assert sorted(p.name for p in clouds.iterdir()) == ["a.usda"]
    no_traceback(result)


def test_overwrite_refuses_a_folder_of_other_files(tmp_path):
    out = tmp_path / "out"
    (out / "sub").mkdir(parents=True)
    (out / "notes.txt").write_text("mine")
    result = invoke("bake", EXAMPLES / "cumulus.usda", "-o", out, "--overwrite", *SMALL)
    assert result.exit_code == 1
    assert "did not write (notes.txt, sub)" in result.stderr
    assert (out / "notes.txt").read_text() == "mine" and (out / "sub").is_dir()


def test_overwrite_replaces_a_previous_bake_as_a_whole(tmp_path):
    out = tmp_path / "out"
    assert invoke("bake", EXAMPLES / "two_lights.usda", "-o", out, *SMALL, "-q").exit_code == 0
    again = invoke("bake", EXAMPLES / "cumulus.usda", "-o", out, *SMALL, "-q")
    assert again.exit_code == 1 and "--overwrite" in again.stderr
    result = invoke("bake", EXAMPLES / "cumulus.usda", "-o", out, *SMALL, "-q", "--overwrite")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["cumulus"]  # old clouds gone
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging left


def test_shade_never_replaces_its_input(tmp_path):
    source = Path(shutil.copy(EXAMPLES / "cumulus.usda", tmp_path / "X.usda"))
    before = source.read_bytes()
    result = invoke("shade", source, "-o", source, "--overwrite")
    assert result.exit_code == 1 and "is the input" in result.stderr
    assert source.read_bytes() == before


def test_bake_into_the_current_folder_is_refused_before_baking(tmp_path, monkeypatch):
    source = shutil.copy(EXAMPLES / "cumulus.usda", tmp_path / "a.usda")
    monkeypatch.chdir(tmp_path)
    result = invoke("bake", source, "-o", ".", "--overwrite", *SMALL)
    assert result.exit_code == 1 and "holds the input" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.usda"]
    no_traceback(result)


def test_bake_into_the_folder_you_are_in_is_refused(tmp_path, monkeypatch):
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    result = invoke("bake", EXAMPLES / "cumulus.usda", "-o", ".", *SMALL)
    assert result.exit_code == 1 and "the folder you are in" in result.stderr
    assert here.is_dir() and sorted(p.name for p in tmp_path.iterdir()) == ["here"]


# --- 3. no tracebacks, and exit codes that say what happened -------------------------------

def test_compare_diff_into_an_uncreatable_folder_is_not_a_failed_comparison(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert invoke("bake", EXAMPLES / "cumulus.usda", "-o", a, *SMALL, "-q").exit_code == 0
    assert invoke("bake", EXAMPLES / "cumulus.usda", "-o", b, *SMALL, "-q",
                  "--phase", "isotropic").exit_code == 0
    (tmp_path / "file").write_text("not a folder")
    result = invoke("compare", a, b, "--diff", tmp_path / "file" / "diffs")
    assert result.exit_code == 3, result.output
    assert "cannot make this folder" in result.stderr
    no_traceback(result)
    assert invoke("compare", a, b).exit_code == 1  # the comparison itself: a failure


@pytest.mark.parametrize("command", [["generate", "cumulus"],
                                     ["shade", str(EXAMPLES / "cumulus.usda")]])
@pytest.mark.parametrize("name", ["x.usdz", "o.txt"])
def test_a_layer_path_usd_cannot_write_is_a_usage_error(tmp_path, command, name):
    result = invoke(*command, "-o", tmp_path / name)
    assert result.exit_code == 2, result.output
    assert "Invalid value for '-o' / '--output'" in result.stderr
    assert not (tmp_path / name).exists()


def test_missing_ref_says_so_without_an_empty_table(tmp_path):
    out = tmp_path / "new"
    assert invoke("bake", EXAMPLES / "cumulus.usda", "-o", out, *SMALL, "-q").exit_code == 0
    result = invoke("compare", tmp_path / "absent", out)
    assert result.exit_code == 1
    assert "REF bake directory missing" in result.stdout
    assert "max error" not in result.stdout  # the table's header, with no rows under it


# --- 6 and 7. usage errors in click's words; nothing silently ignored ----------------------

@pytest.mark.parametrize(("args", "option"), [
    (["--tile", "-64"], "--tile"),
    (["--tile", "100000"], "--tile"),
    (["--frames", "1"], "--frames"),
    (["--frames", "3x"], "--frames"),
    (["--angle-tolerance", "0"], "--angle-tolerance"),
    (["--max-atlas", "10"], "--max-atlas"),
    (["--light-buffer", "2"], "--light-buffer"),
    (["--g", "1.5", "--phase", "henyey-greenstein"], "--g"),
    (["--fov", "180"], "--fov"),
    (["--exposure", "-1"], "--exposure"),
    (["--format", "png,jpg"], "--format"),
    (["--g", "0.5"], "--g"),  # without the Henyey–Greenstein phase it would do nothing
    (["--frames", "3x2", "--layout", "octahedral"], "--frames"),  # COLSxROWS is latlong's
])
def test_out_of_range_and_contradictory_options_exit_2_in_clicks_words(tmp_path, args, option):
    result = invoke("bake", EXAMPLES / "cumulus.usda", "-o", tmp_path / "o", *args)
    assert result.exit_code == 2, result.output
    assert f"Invalid value for '{option}'" in result.stderr, result.stderr
    assert "schemas" not in result.stderr and not (tmp_path / "o").exists()


def test_a_non_power_of_two_tile_warns(tmp_path):
    result = invoke("bake", EXAMPLES / "cumulus.usda", "-o", tmp_path / "o", "--frames", "2",
                    "--tile", "48")
    assert result.exit_code == 0, result.output
    assert "--tile 48 is not a power of two" in result.stderr and "32 or 64" in result.stderr


def test_options_that_do_nothing_warn(tmp_path):
    result = invoke("bake", EXAMPLES / "cumulus.usda", "-o", tmp_path / "o", *SMALL,
                    "--angle-tolerance", "5", "--fov", "30", "--format", "exr",
                    "--alpha", "premultiplied")
    assert result.exit_code == 0, result.output
    for option in ("--angle-tolerance", "--fov", "--alpha"):
        assert f"warning: {option}" in result.stderr, option


def test_a_config_key_typo_says_did_you_mean(tmp_path):
    config = tmp_path / "bake.toml"
    config.write_text("[bake]\ntiel = 64\n")
    result = invoke("bake", EXAMPLES / "cumulus.usda", "-o", tmp_path / "o", "--config", config)
    assert result.exit_code == 1
    assert "bake.tiel: unknown key; did you mean 'tile'?" in result.stderr
    config.write_text("[bake]\ntile = -64\n")
    result = invoke("inspect", EXAMPLES / "cumulus.usda", "--config", config)
    assert result.exit_code == 1
    assert "bake.tile: -64 is not 'auto' or an integer 8..8192" in result.stderr


def test_report_records_the_values_used_not_null(tmp_path):
    out = tmp_path / "o"
    assert invoke("bake", EXAMPLES / "cumulus.usda", "-o", out, *SMALL, "-q").exit_code == 0
    settings = json.loads((out / "report.json").read_text())["settings"]
    assert settings["angle_tolerance"] == 9.5 and settings["convention"] == "amplify"


# --- --json: errors are one document too ----------------------------------------------------

def test_json_errors_are_one_document_on_stdout(tmp_path):
    bad = invoke("bake", tmp_path / "absent.usda", "-o", tmp_path / "o", "--json")
    assert bad.exit_code == 1
    document = json.loads(bad.stdout)
    assert document["exit_code"] == 1 and "absent.usda" in document["error"]["message"]
    usage = invoke("bake", EXAMPLES / "cumulus.usda", "-o", tmp_path / "o", "--tile", "-1",
                   "--json")
    assert usage.exit_code == 2 and json.loads(usage.stdout)["exit_code"] == 2


# --- 8. one bad prim does not block the rest ------------------------------------------------

@pytest.fixture
def field_with_a_bad_cloud(tmp_path) -> tuple[Path, str]:
    path = tmp_path / "field.usda"
    assert invoke("generate", "field", "-o", path, "--particles", "300").exit_code == 0
    stage = Usd.Stage.Open(str(path))
    clouds = [p for p in stage.Traverse() if p.IsA(UsdGeom.Points)]
    assert len(clouds) >= 2
    points = UsdGeom.Points(clouds[0]).GetPointsAttr()
    values = list(points.Get())
    values[3] = (math.nan, 0.0, 0.0)
    points.Set(values)
    stage.GetRootLayer().Save()
    return path, str(clouds[0].GetPath())


def test_inspect_lists_a_bad_prim_under_skipped(field_with_a_bad_cloud):
    path, bad = field_with_a_bad_cloud
    result = invoke("inspect", path, "--json")
    assert result.exit_code == 0, result.output
    stage = json.loads(result.stdout)["stage"]
    assert [s["path"] for s in stage["skipped"]] == [bad]
    assert "points[3]" in stage["skipped"][0]["why"]
    assert bad not in [c["path"] for c in stage["clouds"]] and stage["clouds"]


def test_bake_names_the_bad_prim_and_the_ways_around_it(tmp_path, field_with_a_bad_cloud):
    path, bad = field_with_a_bad_cloud
    result = invoke("bake", path, "-o", tmp_path / "o", *SMALL)
    assert result.exit_code == 1
    assert bad in result.stderr and "--prim" in result.stderr
    assert "--skip-invalid" in result.stderr and not (tmp_path / "o").exists()
    result = invoke("bake", path, "-o", tmp_path / "o", *SMALL, "--skip-invalid", "-q")
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert [s["prim"] for s in report["skipped"]] == [bad]
    assert bad not in [c["prim"] for c in report["clouds"]] and report["clouds"]


# --- 10. help --------------------------------------------------------------------------------

def _commands():
    return sorted(cli.commands)


def test_every_option_of_every_command_is_described():
    for name in _commands():
        for param in cli.commands[name].params:
            if param.param_type_name == "option" and param.name != "help":
                assert param.help, f"{name} {param.opts[0]} has no description"


def test_help_shows_defaults_in_one_style_and_choices():
    text = " ".join(invoke("bake", "--help").output.split())  # as wrapped for any width
    for option, default in (("--layout", "hemi-octahedral"), ("--angle-tolerance", "9.5"),
                            ("--supersample", "1"), ("--light-buffer", "256"),
                            ("--default-radius", "0.5"), ("--g", "0.0")):
        block = text[text.index(option):]
        assert f"[default: {default}" in block[:300], option
    assert "[amplify|godot]" in text
    for name in _commands():
        assert "(default" not in invoke(name, "--help").output, name


def test_the_command_list_is_not_truncated():
    text = invoke("--help").output
    for name in _commands():
        short = cli.commands[name].short_help or ""
        assert short and short in " ".join(text.split()), name  # whole, not cut at "..."


def test_one_particle_is_one_particle(tmp_path):
    result = invoke("generate", "cumulus", "-o", tmp_path / "one.usda", "--particles", "1")
    assert result.exit_code == 0, result.output
    assert "1 particle in" in result.stdout and "1 particles" not in result.stdout


def test_json_keeps_warnings_on_stderr(tmp_path):
    result = invoke("bake", EXAMPLES / "two_lights.usda", "-o", tmp_path / "o", *SMALL,
                    "--exposure", "1", "--json")
    assert result.exit_code == 0
    assert json.loads(result.stdout)["clouds"]  # stdout: the one document
    assert "warning" in result.stderr and "clip at exposure 1" in result.stderr
