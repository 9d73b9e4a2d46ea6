"""compare_paths dispatch, the --json document and the table a person reads."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from cloudbake.compare import (
    BakeVerdict,
    ImageVerdict,
    Thresholds,
    compare_paths,
    format_table,
    verdict_to_dict,
)
from cloudbake.errors import CloudbakeError
from cloudbake.tolerances import TOL
from tests.compare_builders import make_bake, write_png


@pytest.fixture
def failing_bake(tmp_path):
    """Golden and new bakes where cumulus/atlas.png has 30 pixels changed by 3 steps."""
    golden = make_bake(tmp_path / "golden")
    new = tmp_path / "out"
    shutil.copytree(golden, new)
    pixels = np.zeros((24, 24, 4), np.uint8)
    write_png(golden / "cumulus" / "atlas.png", pixels)
    pixels[:5, :6, 0] = 3
    write_png(new / "cumulus" / "atlas.png", pixels)
    return golden, new


def test_two_images_give_an_image_verdict(tmp_path):
    write_png(tmp_path / "a.png", np.zeros((4, 4, 3), np.uint8))
    write_png(tmp_path / "b.png", np.full((4, 4, 3), 1, np.uint8))
    verdict = compare_paths(tmp_path / "a.png", tmp_path / "b.png", Thresholds())
    assert isinstance(verdict, ImageVerdict) and verdict.passed
    assert verdict.max_error == pytest.approx(1 / 255, rel=TOL.float32)


def test_two_directories_give_a_bake_verdict(failing_bake):
    verdict = compare_paths(*failing_bake, Thresholds())
    assert isinstance(verdict, BakeVerdict) and not verdict.passed


def test_directory_against_image_is_an_error(failing_bake):
    golden, new = failing_bake
    with pytest.raises(CloudbakeError, match="cannot compare a directory"):
        compare_paths(golden, new / "cumulus" / "atlas.png", Thresholds())


def test_nothing_to_compare_is_an_error(tmp_path):
    with pytest.raises(CloudbakeError, match="neither"):
        compare_paths(tmp_path / "a", tmp_path / "b", Thresholds())


def test_missing_golden_is_a_failure_of_the_kind_of_the_other(tmp_path, failing_bake):
    _, new = failing_bake
    bake = compare_paths(tmp_path / "absent", new, Thresholds())
    assert isinstance(bake, BakeVerdict) and not bake.passed
    image = compare_paths(tmp_path / "absent.png", new / "cumulus" / "atlas.png", Thresholds())
    assert isinstance(image, ImageVerdict) and not image.passed and "missing" in image.reason


def test_json_document_round_trips_and_carries_the_numbers(failing_bake):
    verdict = compare_paths(*failing_bake, Thresholds())
    document = verdict_to_dict(verdict)
    text = json.dumps(document, allow_nan=False, sort_keys=True)
    assert json.loads(text) == document
    assert document["kind"] == "bake" and document["verdict"] == "fail"
    assert document["passed"] is False
    assert document["thresholds"] == {
        "fail": 0.004, "failpercent": 0.02, "hardfail": 0.012, "warn": 0.008, "warnpercent": 0.02
    }
    images = {i["name"]: i for c in document["clouds"] for i in c["images"]}
    failed = images["cumulus/atlas.png"]
    assert failed["verdict"] == "fail" and failed["nfail"] == 30 and failed["npixels"] == 576
    assert failed["max_error"] == pytest.approx(3 / 255, rel=TOL.float32)
    assert failed["max_at"] == [0, 0]
    assert images["stratus/atlas.png"]["verdict"] == "pass"


def test_json_document_for_one_image(tmp_path):
    write_png(tmp_path / "a.png", np.zeros((4, 4, 3), np.uint8))
    verdict = compare_paths(tmp_path / "a.png", tmp_path / "missing.png", Thresholds())
    document = verdict_to_dict(verdict, Thresholds(fail=0.01))
    json.dumps(document, allow_nan=False)
    assert document["kind"] == "image" and document["verdict"] == "fail"
    assert document["max_error"] is None and document["thresholds"]["fail"] == 0.01


def test_table_has_one_line_per_image_with_its_numbers(failing_bake):
    verdict = compare_paths(*failing_bake, Thresholds())
    lines = format_table(verdict).splitlines()
    images = [image for cloud in verdict.clouds for image in cloud.images]
    assert len(lines) == 1 + len(images) + 1  # header, images, summary
    for image, line in zip(images, lines[1:-1], strict=True):
        assert line.startswith(image.name)
        assert f"{image.max_error:.6f}" in line and f"{image.mean_error:.6f}" in line
        assert f" {image.nfail} " in line and f"{image.fail_percent:.4f}" in line
        assert ("PASS" in line) is image.passed
    failed = next(line for line in lines if line.startswith("cumulus/atlas.png"))
    assert "FAIL" in failed and "30 pixels" in failed
    assert lines[-1].startswith("FAIL: 1 of 2 clouds failed") and "hardfail 0.012" in lines[-1]


def test_table_lists_problems_that_are_not_an_image(failing_bake):
    golden, new = failing_bake
    shutil.rmtree(new / "stratus")
    text = format_table(compare_paths(golden, new, Thresholds()))
    assert "problem: cloud 'stratus' missing in NEW" in text
    assert text.splitlines()[-1].startswith("FAIL: 2 of 2 clouds failed")
