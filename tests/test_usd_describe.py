"""inspect's summary of a scene: bounds that hold every ball, the primvars in use, the sources."""

from __future__ import annotations

import json

import numpy as np

from cloudbake.scene import Cloud, Scene, default_sun
from cloudbake.usd.describe import describe, describe_cloud


def test_bounds_hold_each_particles_ball():
    cloud = Cloud.from_arrays("c", [[0.0, 0.0, 0.0], [4.0, 1.0, -2.0]], [1.0, 0.5])
    summary = describe_cloud(Scene("s.usda", [cloud], []), cloud)
    assert summary["bounds"] == {"min": [-1.0, -1.0, -2.5], "max": [4.5, 1.5, 1.0]}
    assert summary["radius"] == {"min": 0.5, "max": 1.0} and summary["count"] == 2
    sphere = summary["bounding_sphere"]
    reach = np.linalg.norm(cloud.positions - sphere["centre"], axis=1) + cloud.radii
    assert np.all(reach <= sphere["radius"] + 1e-12)  # every ball inside the sphere


def test_a_python_scene_lists_the_fields_off_their_defaults_as_primvars():
    plain = Cloud.from_arrays("a", np.zeros((2, 3)), 1.0)
    tinted = Cloud.from_arrays("b", np.zeros((2, 3)), 1.0, tint=[1.0, 0.5, 0.5], density=2.0)
    scene = Scene("s.usda", [plain, tinted], [])
    assert describe_cloud(scene, plain)["primvars"] == []
    assert describe_cloud(scene, tinted)["primvars"] == ["displayColor", "cloudbake:density"]


def test_a_read_scene_lists_what_the_reader_used():
    cloud = Cloud.from_arrays("a", np.zeros((1, 3)), 1.0, path="/a")
    scene = Scene("s.usda", [cloud], [])
    scene.primvars_used = {"/a": ["displayOpacity"]}  # as read_stage records it
    assert describe_cloud(scene, cloud)["primvars"] == ["displayOpacity"]


def test_the_scene_summary_is_json_with_its_sources_and_defaults():
    scene = Scene("in.usda", [Cloud.from_arrays("a", np.zeros((1, 3)), 1.0)], [default_sun()],
                  up_axis="Z", meters_per_unit=0.01, default_light=True,
                  skipped=[("/bad", "no points")], notes=["upAxis not authored"])
    summary = json.loads(json.dumps(describe(scene)))
    assert (summary["source_up_axis"], summary["source_meters_per_unit"]) == ("Z", 0.01)
    assert summary["baked_space"] == {"up_axis": "Y", "units": "m"}
    assert summary["time"] == "default" and summary["default_light"] is True
    assert summary["lights"][0]["name"] == "sun"
    assert summary["skipped"] == [{"path": "/bad", "why": "no points"}]
    assert describe(Scene("t.usda", [], [], time=24.0))["time"] == 24.0
