"""The bake's orchestration (bake.py): what inspect plans is what bake does, every output is
there and valid, the input's digest is its bytes', and a bad cloud stops it before the folder."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from cloudbake.bake import bake_stage, input_digest, inspect_stage, shade_stage
from cloudbake.config import BakeOptions
from cloudbake.errors import CloudbakeError
from cloudbake.generate import generate_stage

SMALL = BakeOptions(frames=2, tile=32)


@pytest.fixture(scope="module")
def field(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("field") / "field.usda"
    generate_stage("field", str(path), particles=3)  # three clouds of one particle
    return path


def test_the_bake_does_what_inspect_plans(field, tmp_path, validate_outputs):
    planned = inspect_stage(str(field), SMALL)
    report = bake_stage(str(field), str(tmp_path / "out"), SMALL)
    validate_outputs(tmp_path / "out")
    assert [c["name"] for c in report["clouds"]] == [c["name"] for c in planned["stage"]["clouds"]]
    for cloud, plan in zip(report["clouds"], planned["plans"], strict=True):
        assert (cloud["cols"], cloud["rows"], cloud["tile"]) == (plan["cols"], plan["rows"],
                                                                 plan["tile"])
        assert cloud["atlas"] == plan["atlas"]
    assert report["input"]["sha256"] == hashlib.sha256(field.read_bytes()).hexdigest()
    assert input_digest(str(field)) == report["input"]["sha256"]
    assert set(report["timings"]) >= {"read_and_plan", "total"}


def test_shade_writes_a_layer_over_its_input(field, tmp_path):
    report = shade_stage(str(field), str(tmp_path / "lit.usda"), SMALL)
    assert (tmp_path / "lit.usda").is_file()
    assert report["output"] == str(tmp_path / "lit.usda") and report["clouds"]


def test_an_impossible_plan_is_refused_before_the_folder_exists(field, tmp_path):
    too_big = BakeOptions(frames=8, tile=512, max_atlas=2048)
    with pytest.raises(CloudbakeError, match="over --max-atlas 2048"):
        bake_stage(str(field), str(tmp_path / "out"), too_big)
    assert not (tmp_path / "out").exists() and list(tmp_path.iterdir()) == []
