"""The bake's JSON records: the rounding policy, the lights at their own precision, the entry a
cloud gets in report.json and what inspect says of its plan, all valid against the schemas."""

from __future__ import annotations

import numpy as np

from cloudbake.atlas.pack import Packing
from cloudbake.config import BakeOptions
from cloudbake.plan import plan_cloud
from cloudbake.records import (
    LIGHT_DIGITS,
    cloud_entry,
    cloud_manifest,
    inspect_report,
    light_records,
    packing_record,
    timing_record,
)
from cloudbake.scene import Cloud, Light, Scene
from cloudbake.schemas import validation_errors

CLOUD = Cloud.from_arrays("c", [[1.0, 2.0, 3.0], [1.0, 2.0, 5.0]], 1.0, path="/World/c")
OPTIONS = BakeOptions(frames=2, tile=32)
LIGHT = Light("sun", "/sun", np.array([1 / 3, -2 / 3, 2 / 3]), np.array([1.0, 0.5, -0.0]))


def test_lights_keep_nine_places_and_never_a_negative_zero():
    (record,) = light_records([LIGHT])
    assert record["direction"] == [round(1 / 3, LIGHT_DIGITS), round(-2 / 3, 9), round(2 / 3, 9)]
    assert record["color"] == [1.0, 0.5, 0.0] and str(record["color"][2]) == "0.0"


def test_timings_are_sorted_at_four_places():
    assert timing_record({"total": 1.234567, "read": 0.00004}) == {"read": 0.0, "total": 1.2346}
    assert list(timing_record({"b": 1, "a": 2})) == ["a", "b"]


def test_a_clouds_entry_says_what_its_plan_chose_and_what_its_writers_found():
    plan = plan_cloud(CLOUD, OPTIONS)
    entry = cloud_entry(CLOUD, plan, OPTIONS, [3], {"glb_clipped_components": 0})
    assert entry["bounds"] == {"centre": [1.0, 2.0, 4.0], "radius": 2.0, "units": "m"}
    assert (entry["cols"], entry["rows"], entry["tile"]) == (2, 2, 32)
    assert entry["atlas"] == {"w": 64, "h": 64}
    assert entry["light_pass"] == {"method": "exact", "round_trips": [3]}
    assert entry["glb_clipped_components"] == 0


def test_the_manifest_of_a_plan_is_schema_valid_and_names_its_cloud():
    scene = Scene("in.usda", [CLOUD], [LIGHT])
    manifest = cloud_manifest(CLOUD, plan_cloud(CLOUD, OPTIONS), scene, OPTIONS)
    assert validation_errors(manifest, "manifest") == []
    assert manifest["cloudbake"]["cloud"] == {"name": "c", "prim": "/World/c"}
    maps = cloud_manifest(CLOUD, plan_cloud(CLOUD, OPTIONS), scene,
                          BakeOptions(frames=2, tile=32, maps=("six-way",)))
    assert "six-way" in maps["cloudbake"]["maps"]


def test_inspect_gives_each_region_of_a_pack():
    scene = Scene("in.usda", [CLOUD], [LIGHT])
    packing = Packing(64, 64, {"/World/c": (0, 0, 64, 64)})
    report = inspect_report("in.usda", scene, [(CLOUD, plan_cloud(CLOUD, OPTIONS))], packing)
    assert report["plans"][0]["region"] == {"x": 0, "y": 0, "w": 64, "h": 64}
    assert report["packing"]["atlas"] == {"w": 64, "h": 64}
    assert packing_record(packing, 1, OPTIONS)["images"] == ["atlas.png", "atlas.exr"]
