"""Malformed USD (README, "Commands"): a CloudbakeError naming the file, the prim and the index."""

from __future__ import annotations

import math

import pytest
from pxr import Sdf, UsdGeom

from cloudbake.errors import CloudbakeError
from cloudbake.usd import read_stage
from tests.stages import new_stage

GOOD = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0), (3.0, 0.0, 0.0)]


def stage_with(path, points=GOOD, widths=(1.0,), primvar=None) -> str:
    """One Points prim /World/cloud; `primvar` = (name, Sdf type, values)."""
    stage = new_stage(path, meters_per_unit=1.0)
    prim = UsdGeom.Points.Define(stage, "/World/cloud")
    if points is not None:
        prim.GetPointsAttr().Set(points)
    if widths is not None:
        prim.GetWidthsAttr().Set(list(widths))
    if primvar:
        name, type_name, values = primvar
        UsdGeom.PrimvarsAPI(prim).CreatePrimvar(name, type_name, "vertex").Set(values)
    stage.Save()
    return str(path)


def raises(path, *fragments, prim="/World/cloud") -> CloudbakeError:
    with pytest.raises(CloudbakeError) as caught:
        read_stage(path)
    error = caught.value
    assert error.file == str(path)
    assert error.prim == prim
    message = str(error)
    assert str(path) in message
    for fragment in fragments:
        assert fragment in message, message
    return error


def test_widths_count_differs_from_points(tmp_path):
    path = stage_with(tmp_path / "s.usda", widths=(1.0, 1.0, 1.0))
    raises(path, "widths has 3 values for 4 points")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_positions_name_the_first_bad_index(tmp_path, bad):
    points = list(GOOD)
    points[2] = (0.0, bad, 0.0)
    points[3] = (bad, 0.0, 0.0)
    raises(stage_with(tmp_path / "s.usda", points=points), "points[2]", "not finite")


@pytest.mark.parametrize("bad", [-1.0, 0.0, math.nan])
def test_widths_must_be_positive(tmp_path, bad):
    path = stage_with(tmp_path / "s.usda", widths=(1.0, bad, -2.0, 1.0))
    raises(path, "widths[1]", "> 0")


@pytest.mark.parametrize("points", [None, []])
def test_empty_points_prim(tmp_path, points):
    raises(stage_with(tmp_path / "s.usda", points=points), "no points")


@pytest.mark.parametrize(
    "type_name",
    [Sdf.ValueTypeNames.StringArray, Sdf.ValueTypeNames.IntArray, Sdf.ValueTypeNames.TokenArray],
)
def test_unknown_primvar_type(tmp_path, type_name):
    values = {"string[]": ["a"] * 4, "int[]": [1] * 4, "token[]": ["a"] * 4}[str(type_name)]
    path = stage_with(tmp_path / "s.usda", primvar=("cloudbake:albedo", type_name, values))
    raises(path, "primvars:cloudbake:albedo", f"type {type_name}")


def test_wrong_primvar_count(tmp_path):
    colours = [(1.0, 1.0, 1.0)] * 3
    path = stage_with(
        tmp_path / "s.usda", primvar=("displayColor", Sdf.ValueTypeNames.Color3fArray, colours)
    )
    raises(path, "primvars:displayColor has 3 values for 4 points")


def test_primvar_out_of_range_names_the_index(tmp_path):
    opacity = [0.5, 0.5, 0.5, 1.5]
    path = stage_with(
        tmp_path / "s.usda", primvar=("displayOpacity", Sdf.ValueTypeNames.FloatArray, opacity)
    )
    raises(path, "primvars:displayOpacity[3]")


def test_missing_file(tmp_path):
    raises(tmp_path / "nowhere.usda", "no such file", prim=None)


@pytest.mark.parametrize(
    ("name", "content"),
    [
        ("text.usda", b"hello, not a layer"),
        ("image.usdc", b"\x89PNG\r\n\x1a\n" + bytes(64)),
        ("notes.txt", b"#usda 1.0\n"),
    ],
)
def test_wrong_file_type(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    error = raises(path, "cannot be read as USD", prim=None)
    assert "Error in" not in str(error)  # pxr's C++ location is not the user's message


def test_a_directory_is_not_a_stage(tmp_path):
    raises(tmp_path, "directory", prim=None)


def test_stage_without_points(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    UsdGeom.Xform.Define(stage, "/World")
    stage.Save()
    raises(tmp_path / "s.usda", "no UsdGeom.Points prim", prim=None)


def test_only_guides_is_an_error_that_says_why(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    UsdGeom.Points.Define(stage, "/g").CreatePurposeAttr(UsdGeom.Tokens.guide)
    stage.Save()
    raises(tmp_path / "s.usda", "no UsdGeom.Points prim", "/g: guide purpose", prim=None)


@pytest.mark.parametrize(
    ("selection", "fragment"),
    [
        ("/World/nothing", "no prim at this path"),
        ("World", "not an absolute prim path"),
        ("/World/cloud.points", "not an absolute prim path"),
    ],
)
def test_unknown_prim_selection(tmp_path, selection, fragment):
    path = stage_with(tmp_path / "s.usda")
    with pytest.raises(CloudbakeError, match=fragment) as caught:
        read_stage(path, prims=[selection])
    assert caught.value.prim == selection and caught.value.file == path


def test_selection_without_points_under_it(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    UsdGeom.Points.Define(stage, "/A/cloud").GetPointsAttr().Set(GOOD)
    UsdGeom.Xform.Define(stage, "/B")
    stage.Save()
    with pytest.raises(CloudbakeError, match="no UsdGeom.Points prim at or under") as caught:
        read_stage(tmp_path / "s.usda", prims=["/A", "/B"])
    assert caught.value.prim == "/B"


def test_missing_referenced_layer(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    stage.DefinePrim("/World").GetReferences().AddReference("./gone.usda")
    stage.Save()
    raises(tmp_path / "s.usda", "does not compose", "gone.usda", prim=None)


def test_bad_time_and_default_radius(tmp_path):
    path = stage_with(tmp_path / "s.usda")
    with pytest.raises(CloudbakeError, match="time"):
        read_stage(path, time=math.nan)
    with pytest.raises(CloudbakeError, match="default radius"):
        read_stage(path, default_radius=0.0)
