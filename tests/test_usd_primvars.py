"""Per-point data of a Points prim: constant or vertex values, indexed primvars flattened,
primvars:widths over widths, and the first bad index named.

(The same refusals through read_stage, as a user meets them: tests/test_usd_invalid.py.)
"""

from __future__ import annotations

import numpy as np
import pytest
from pxr import Sdf, Usd, UsdGeom, Vt

from cloudbake.errors import CloudbakeError
from cloudbake.usd.primvars import (
    POINT_PRIMVARS,
    first_bad,
    per_point,
    read_point_primvar,
    read_widths,
)
from tests.stages import add_points, new_stage

NOW = Usd.TimeCode.Default()
SPECS = {spec.name: spec for spec in POINT_PRIMVARS}


@pytest.fixture
def points(tmp_path):
    stage = new_stage(tmp_path / "s.usda")  # held while the test runs: the prim lives in it
    yield add_points(stage, "/P")  # three points


def test_first_bad_is_the_first_row_with_any_bad_component():
    assert first_bad(np.array([[False, False], [False, True], [True, True]])) == 1
    assert first_bad(np.array([False, False, True])) == 2


def test_one_value_is_every_points_and_n_values_are_kept():
    np.testing.assert_array_equal(per_point(np.array([2.0]), 3, "w", "f", "/P"), [2.0] * 3)
    np.testing.assert_array_equal(per_point(np.array([1.0, 2, 3]), 3, "w", "f", "/P"), [1, 2, 3])
    with pytest.raises(CloudbakeError, match=r"^f: /P: w has 2 values for 3 points"):
        per_point(np.array([1.0, 2.0]), 3, "w", "f", "/P")


def test_primvars_widths_win_over_widths(points):
    assert read_widths(points, 3, NOW, "f") is None
    points.GetWidthsAttr().Set([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(read_widths(points, 3, NOW, "f"), [1.0, 2.0, 3.0])
    UsdGeom.PrimvarsAPI(points).CreatePrimvar("widths", Sdf.ValueTypeNames.FloatArray,
                                              UsdGeom.Tokens.constant).Set([0.5])
    np.testing.assert_array_equal(read_widths(points, 3, NOW, "f"), [0.5, 0.5, 0.5])


def test_an_indexed_primvar_is_flattened_per_point(points):
    primvar = UsdGeom.PrimvarsAPI(points).CreatePrimvar(
        "displayColor", Sdf.ValueTypeNames.Color3fArray, UsdGeom.Tokens.vertex)
    primvar.Set([(1.0, 0.0, 0.0), (0.0, 0.0, 1.0)])
    primvar.SetIndices(Vt.IntArray([1, 0, 1]))
    values = read_point_primvar(points, SPECS["displayColor"], 3, NOW, "f")
    np.testing.assert_array_equal(values, [[0, 0, 1], [1, 0, 0], [0, 0, 1]])


def test_scalars_come_back_flat_and_unauthored_is_none(points):
    assert read_point_primvar(points, SPECS["displayOpacity"], 3, NOW, "f") is None
    UsdGeom.PrimvarsAPI(points).CreatePrimvar(
        "displayOpacity", Sdf.ValueTypeNames.DoubleArray).Set([0.25, 0.5, 1.0])
    values = read_point_primvar(points, SPECS["displayOpacity"], 3, NOW, "f")
    assert values.shape == (3,) and values.tolist() == [0.25, 0.5, 1.0]


def test_out_of_range_wrong_type_and_element_size_are_refused(points):
    api = UsdGeom.PrimvarsAPI(points)
    api.CreatePrimvar("cloudbake:albedo", Sdf.ValueTypeNames.FloatArray).Set([0.5, 1.5, 0.5])
    with pytest.raises(CloudbakeError, match=r"primvars:cloudbake:albedo\[1\] = \[1.5\]: values "
                                             r"must be finite and in \[0, 1\]"):
        read_point_primvar(points, SPECS["cloudbake:albedo"], 3, NOW, "f")
    api.CreatePrimvar("cloudbake:density", Sdf.ValueTypeNames.IntArray).Set([1, 2, 3])
    with pytest.raises(CloudbakeError, match="has type int\\[\\]; expected one of double"):
        read_point_primvar(points, SPECS["cloudbake:density"], 3, NOW, "f")
    sized = api.CreatePrimvar("displayOpacity", Sdf.ValueTypeNames.FloatArray)
    sized.Set([1.0] * 6)
    sized.SetElementSize(2)
    with pytest.raises(CloudbakeError, match="elementSize 2; only 1 is supported"):
        read_point_primvar(points, SPECS["displayOpacity"], 3, NOW, "f")
