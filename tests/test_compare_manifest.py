"""manifest_difference: the first difference an engine would notice, and only such differences."""

from __future__ import annotations

import copy

import pytest

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.compare.manifest import (
    EXPOSURE_ATOL,
    MANIFEST_VECTOR_ATOL,
    manifest_difference,
    manifest_image_names,
)
from cloudbake.views.layouts import make_layout
from tests.clouds import synthetic_manifest

REF = synthetic_manifest(make_layout("hemi-octahedral", 2), AtlasLayout(2, 2, cell=16, gutter=2))


def _changed(edit) -> dict:
    new = copy.deepcopy(REF)
    edit(new)
    return new


def test_a_manifest_equals_itself_and_ignores_what_engines_do_not_read():
    assert manifest_difference(REF, copy.deepcopy(REF)) is None

    def unread(m):
        m["meta"]["version"] = "9.9.9"
        m["cloudbake"]["errors"] = {"anything": 1}
        m["cloudbake"]["a_newer_key"] = [1, 2, 3]
    assert manifest_difference(REF, _changed(unread)) is None


@pytest.mark.parametrize(("edit", "found"), [
    (lambda m: m["meta"]["size"].update(w=64), "meta.size.w: 32 in REF, 64 in NEW"),
    (lambda m: m["frames"]["frame_r00_c01"]["frame"].update(x=17),
     "frames.frame_r00_c01.frame.x: 18 in REF, 17 in NEW"),
    (lambda m: m["cloudbake"]["layout"].update(convention="unity"),
     'cloudbake.layout.convention: "amplify" in REF, "unity" in NEW'),
    (lambda m: m["cloudbake"]["tile"].update(gutter=4), "cloudbake.tile.gutter: 2 in REF, 4"),
    (lambda m: m["cloudbake"]["model"].update(attenuation=1),  # a bool is not the number 1
     "cloudbake.model.attenuation: true in REF, 1 in NEW"),
    (lambda m: m["cloudbake"]["images"].pop("atlas.exr"), "cloudbake.images: "),
])
def test_the_first_difference_is_named_with_both_values(edit, found):
    assert manifest_difference(REF, _changed(edit)).startswith(found)


def test_renamed_frames_are_listed_by_side():
    def rename(m):
        m["frames"]["frame_x"] = m["frames"].pop("frame_r00_c00")
    assert manifest_difference(REF, _changed(rename)) == (
        'frames: only in REF ["frame_r00_c00"], only in NEW ["frame_x"]')


def test_frame_vectors_agree_within_their_tolerance_only():
    def nudge(by):
        return lambda m: m["cloudbake"]["frames"][1]["direction"].__setitem__(
            0, m["cloudbake"]["frames"][1]["direction"][0] + by)
    assert manifest_difference(REF, _changed(nudge(0.5 * MANIFEST_VECTOR_ATOL))) is None
    found = manifest_difference(REF, _changed(nudge(2 * MANIFEST_VECTOR_ATOL)))
    assert found.startswith("cloudbake.frames[1].direction[0]: ")

    def fewer(m):
        m["cloudbake"]["frames"].pop()
    assert manifest_difference(REF, _changed(fewer)) == (
        "cloudbake.frames: 4 frames in REF, 3 in NEW")


def test_the_exposure_factor_agrees_within_its_tolerance():
    ref = _changed(lambda m: m["cloudbake"].update(exposure={"factor": 0.5}))
    close = _changed(lambda m: m["cloudbake"].update(exposure={"factor": 0.5 + EXPOSURE_ATOL / 2}))
    far = _changed(lambda m: m["cloudbake"].update(exposure={"factor": 0.6}))
    assert manifest_difference(ref, close) is None
    assert manifest_difference(ref, far) == ("cloudbake.exposure.factor: 0.5 in REF, 0.6 in NEW")
    assert manifest_difference(ref, REF) == "cloudbake.exposure.factor: 0.5 in REF, absent in NEW"


def test_image_names():
    assert manifest_image_names(REF) == ["atlas.exr", "atlas.png"]
    assert manifest_image_names({}) == []
