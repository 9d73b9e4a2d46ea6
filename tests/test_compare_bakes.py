"""compare_bakes: clouds, manifests and images of two bake folders; nothing missing passes."""

from __future__ import annotations

import json
import shutil

import numpy as np
import OpenImageIO as oiio
import pytest

from cloudbake.compare import Thresholds, compare_bakes
from tests.compare_builders import edit_manifest, make_bake, read_float, write_exr

IMAGES = ("atlas.exr", "atlas.png", "preview.png")


@pytest.fixture
def bakes(tmp_path):
    """A golden bake and an identical new one."""
    golden = make_bake(tmp_path / "golden")
    new = tmp_path / "out"
    shutil.copytree(golden, new)
    return golden, new


def image_verdicts(verdict) -> dict:
    return {image.name: image for cloud in verdict.clouds for image in cloud.images}


def all_problems(verdict) -> str:
    return "\n".join(list(verdict.problems) + [p for c in verdict.clouds for p in c.problems])


def test_identical_bakes_pass_and_every_image_is_compared(bakes):
    verdict = compare_bakes(*bakes, Thresholds())
    assert verdict.passed, all_problems(verdict)
    assert [cloud.name for cloud in verdict.clouds] == ["cumulus", "stratus"]
    expected = {f"{cloud}/{image}" for cloud in ("cumulus", "stratus") for image in IMAGES}
    assert set(image_verdicts(verdict)) == expected
    assert all(image.max_error == 0.0 for image in image_verdicts(verdict).values())


def test_report_and_extra_manifest_keys_are_not_compared(bakes):
    golden, new = bakes
    (new / "report.json").write_text(json.dumps({"timings": {"total_s": 99.0}}), "utf-8")

    def extra(document):
        document["cloudbake"]["errors"]["angular_max_deg"] = 3.0
        document["cloudbake"]["version"] = "9.9"
        document["frames"]["frame_0_0"]["sourceSize"] = {"w": 8, "h": 8}

    edit_manifest(new / "cumulus" / "atlas.json", extra)
    verdict = compare_bakes(golden, new, Thresholds())
    assert verdict.passed, all_problems(verdict)


def _set(*path_and_value):
    *path, value = path_and_value

    def edit(document):
        node = document
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return edit


def _rename_frame(document):
    document["frames"]["frame_9_9"] = document["frames"].pop("frame_2_2")


def _nudge(key, amount):
    def edit(document):
        document["cloudbake"]["frames"][2][key][0] += amount

    return edit


MANIFEST_CHANGES = {
    "meta.size.w": _set("meta", "size", "w", 48),
    "frames: only in REF": _rename_frame,
    "frames.frame_1_2.frame.w": _set("frames", "frame_1_2", "frame", "w", 7),
    "cloudbake.layout.name": _set("cloudbake", "layout", "name", "octahedral"),
    "cloudbake.layout.convention": _set("cloudbake", "layout", "convention", "godot"),
    "cloudbake.layout.cols": _set("cloudbake", "layout", "cols", 4),
    "cloudbake.layout.rows": _set("cloudbake", "layout", "rows", 2),
    "cloudbake.frames[2].direction": _nudge("direction", 1e-3),
    "cloudbake.frames[2].up": _nudge("up", 1e-3),
    "cloudbake.frames[4].row": _set("cloudbake", "frames", 4, "row", 0),
    "cloudbake.tile.gutter": _set("cloudbake", "tile", "gutter", 2),
    "cloudbake.model.albedo": _set("cloudbake", "model", "albedo", 0.8),
    "cloudbake.model.phase": _set("cloudbake", "model", "phase", "isotropic"),
    "cloudbake.images": lambda d: d["cloudbake"]["images"].pop("atlas.exr"),
    "cloudbake.images.atlas.png.alpha":
        lambda d: d["cloudbake"]["images"]["atlas.png"].update(alpha="premultiplied"),
    "cloudbake.exposure.factor": lambda d: d["cloudbake"].update(exposure={"factor": 0.5}),
}


@pytest.mark.parametrize("key", list(MANIFEST_CHANGES))
def test_manifest_difference_fails_naming_the_key(bakes, key):
    golden, new = bakes
    edit_manifest(new / "stratus" / "atlas.json", MANIFEST_CHANGES[key])
    verdict = compare_bakes(golden, new, Thresholds())
    assert not verdict.passed
    cumulus, stratus = verdict.clouds
    assert cumulus.passed and not stratus.passed
    assert len(stratus.problems) == 1
    assert stratus.problems[0].startswith(f"stratus/atlas.json differs at {key}")


@pytest.mark.parametrize("key", ["direction", "up"])
def test_direction_change_within_tolerance_passes(bakes, key):
    golden, new = bakes
    edit_manifest(new / "stratus" / "atlas.json", _nudge(key, 1e-6))
    verdict = compare_bakes(golden, new, Thresholds())
    assert verdict.passed, all_problems(verdict)


@pytest.mark.parametrize("side", ["golden", "out"])
def test_missing_cloud_fails_naming_it(bakes, side):
    golden, new = bakes
    shutil.rmtree((golden if side == "golden" else new) / "stratus")
    verdict = compare_bakes(golden, new, Thresholds())
    assert not verdict.passed
    stratus = next(cloud for cloud in verdict.clouds if cloud.name == "stratus")
    assert not stratus.passed and "'stratus' missing in" in stratus.problems[0]
    assert ("REF" if side == "golden" else "NEW") in stratus.problems[0]


@pytest.mark.parametrize("image", IMAGES)
def test_missing_image_fails_naming_it(bakes, image):
    golden, new = bakes
    (new / "cumulus" / image).unlink()
    verdict = compare_bakes(golden, new, Thresholds())
    assert not verdict.passed
    verdicts = image_verdicts(verdict)
    failed = [name for name, v in verdicts.items() if not v.passed]
    assert failed == [f"cumulus/{image}"]
    assert "missing" in verdicts[f"cumulus/{image}"].reason
    assert str(new / "cumulus" / image) in verdicts[f"cumulus/{image}"].reason


def test_one_pixel_over_hardfail_fails_that_image_only(bakes, tmp_path):
    golden, new = bakes
    image = oiio.ImageInput.open(str(golden / "cumulus" / "atlas.exr"))
    values = image.read_image(oiio.FLOAT)
    image.close()
    values[5, 6, 2] += 0.25
    write_exr(new / "cumulus" / "atlas.exr", values)
    verdict = compare_bakes(golden, new, Thresholds(), diff_dir=tmp_path / "diffs")
    assert not verdict.passed
    verdicts = image_verdicts(verdict)
    assert [n for n, v in verdicts.items() if not v.passed] == ["cumulus/atlas.exr"]
    assert verdicts["cumulus/atlas.exr"].max_at == (6, 5)
    written = sorted(p.relative_to(tmp_path / "diffs").as_posix()
                     for p in (tmp_path / "diffs").rglob("*"))
    assert written == ["cumulus", "cumulus/atlas_exr-alpha-diff.png", "cumulus/atlas_exr-diff.png"]
    colour = read_float(tmp_path / "diffs" / "cumulus" / "atlas_exr-diff.png")
    assert colour[5, 6, 2] == 1.0 and np.count_nonzero(colour) == 1


def test_bake_without_clouds_fails(tmp_path):
    (tmp_path / "golden").mkdir()
    new = make_bake(tmp_path / "out", clouds=("cumulus",))
    verdict = compare_bakes(tmp_path / "golden", new, Thresholds())
    assert not verdict.passed
    assert "REF holds no cloud" in verdict.problems[0]
    assert "'cumulus' missing in REF" in verdict.clouds[0].problems[0]


def test_missing_golden_directory_fails_instead_of_raising(tmp_path):
    new = make_bake(tmp_path / "out", clouds=("cumulus",))
    verdict = compare_bakes(tmp_path / "no-such-golden", new, Thresholds())
    assert not verdict.passed
    assert "REF bake directory missing" in verdict.problems[0]


def test_unreadable_manifest_fails_naming_it(bakes):
    golden, new = bakes
    (new / "cumulus" / "atlas.json").write_text("{ not json", encoding="utf-8")
    verdict = compare_bakes(golden, new, Thresholds())
    assert not verdict.passed
    assert "unreadable manifest" in all_problems(verdict)
    assert str(new / "cumulus" / "atlas.json") in all_problems(verdict)


def test_manifest_image_names_cannot_leave_the_cloud_folder(bakes):
    golden, new = bakes
    for root in bakes:
        edit_manifest(root / "cumulus" / "atlas.json",
                      lambda d: d["cloudbake"]["images"].update({"../report.json": {}}))
    verdict = compare_bakes(golden, new, Thresholds())
    assert not verdict.passed
    assert "'../report.json' is not a plain file name" in all_problems(verdict)
