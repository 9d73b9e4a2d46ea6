"""Opening a stage and reading its axes: pxr's failures as one clear CloudbakeError.

(Missing, wrong-type and uncomposable files through read_stage: tests/test_usd_invalid.py.)
"""

from __future__ import annotations

import pytest
from pxr import Tf, Usd

from cloudbake.errors import CloudbakeError
from cloudbake.usd.stage import open_stage, stage_axes, tf_message
from tests.stages import add_points, new_stage


def test_tf_message_keeps_the_human_part_only():
    text = ("Error in 'pxrInternal::SdfLayer::_Read' at line 1036 in file sdf/layer.cpp : "
            "'Failed to open layer @x.usda@'")
    assert tf_message(RuntimeError("\n" + text + "\n")) == "Failed to open layer @x.usda@"
    assert tf_message(RuntimeError("plain words")) == "plain words"
    assert tf_message(RuntimeError("")) == "RuntimeError"


def test_a_real_pxr_error_is_reduced_to_its_message(tmp_path):
    bad = tmp_path / "bad.usda"
    bad.write_text("#usda 1.0\n(\n  not metadata at all\n")
    with pytest.raises(Tf.ErrorException) as caught:
        Usd.Stage.Open(str(bad))
    message = tf_message(caught.value)
    assert message and "Error in" not in message and ".cpp" not in message


def test_open_stage_loads_every_payload(tmp_path):
    payload = new_stage(tmp_path / "payload.usda")
    add_points(payload, "/Cloud")
    payload.SetDefaultPrim(payload.GetPrimAtPath("/Cloud"))
    payload.Save()
    root = new_stage(tmp_path / "root.usda")
    root.DefinePrim("/World/Cloud").GetPayloads().AddPayload("./payload.usda")
    root.Save()
    stage = open_stage(str(tmp_path / "root.usda"))
    assert stage.GetPrimAtPath("/World/Cloud").IsLoaded()
    assert stage.GetPrimAtPath("/World/Cloud").GetTypeName() == "Points"


def test_authored_axes_give_no_notes_and_unauthored_ones_say_what_was_assumed(tmp_path):
    authored = new_stage(tmp_path / "a.usda", up_axis="Z", meters_per_unit=0.01)
    assert stage_axes(authored, "a.usda") == ("Z", 0.01, [])
    bare = new_stage(tmp_path / "b.usda")
    up, unit, notes = stage_axes(bare, "b.usda")
    assert (up, unit) == ("Y", 0.01)  # USD's fallbacks: Y up, centimetres
    assert notes == ["upAxis not authored: Y assumed (USD's fallback)",
                     "metersPerUnit not authored: 0.01 assumed (USD's fallback, centimetres)"]


def test_an_x_up_stage_or_a_non_positive_unit_is_refused_naming_the_file(tmp_path):
    sideways = new_stage(tmp_path / "x.usda")
    sideways.SetMetadata("upAxis", "X")
    with pytest.raises(CloudbakeError, match=r"^x.usda: upAxis 'X' is not supported \(Y or Z\)"):
        stage_axes(sideways, "x.usda")
    flat = new_stage(tmp_path / "u.usda", up_axis="Y", meters_per_unit=0.0)
    with pytest.raises(CloudbakeError, match=r"^u.usda: metersPerUnit 0.0 must be > 0"):
        stage_axes(flat, "u.usda")
