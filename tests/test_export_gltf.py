"""particles.glb: parsed back by a reader written here, and checked by the Khronos validator."""

from __future__ import annotations

import json
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cloudbake.export import write_glb
from cloudbake.tolerances import TOL
from tests.node_tools import need_node_package

ROOT = Path(__file__).resolve().parents[1]
COMPONENTS = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}


def read_glb(path) -> tuple[dict, dict[str, np.ndarray]]:
    """(glTF JSON, attribute arrays) of a GLB, per glTF 2.0 "GLB File Format"."""
    data = Path(path).read_bytes()
    magic, version, length = struct.unpack_from("<III", data, 0)
    assert (magic, version, length) == (0x46546C67, 2, len(data))
    json_length, json_type = struct.unpack_from("<II", data, 12)
    assert json_type == 0x4E4F534A and json_length % 4 == 0
    document = json.loads(data[20 : 20 + json_length])
    offset = 20 + json_length
    bin_length, bin_type = struct.unpack_from("<II", data, offset)
    assert bin_type == 0x004E4942 and bin_length % 4 == 0
    assert offset + 8 + bin_length == len(data)
    binary = data[offset + 8 :]
    arrays = {}
    primitive = document["meshes"][0]["primitives"][0]
    for name, index in primitive["attributes"].items():
        accessor = document["accessors"][index]
        view = document["bufferViews"][accessor["bufferView"]]
        assert accessor["componentType"] == 5126 and view["byteOffset"] % 4 == 0
        width = COMPONENTS[accessor["type"]]
        raw = binary[view["byteOffset"] : view["byteOffset"] + view["byteLength"]]
        arrays[name] = np.frombuffer(raw, dtype="<f4").reshape(accessor["count"], width)
    return document, arrays


def particles(n=50, offset=0.0, seed=0):
    rng = np.random.default_rng(seed)
    positions = rng.normal(size=(n, 3)) * 100.0 + offset
    colors = rng.uniform(0.0, 1.0, (n, 4))
    radii = rng.uniform(1.0, 10.0, n)
    return positions, colors, radii


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_glb_round_trip(tmp_path, offset):
    positions, colors, radii = particles(offset=offset)
    assert write_glb(tmp_path / "p.glb", positions, colors, radii) == 0
    document, arrays = read_glb(tmp_path / "p.glb")
    assert document["asset"] == {"version": "2.0", "generator": "cloudbake"}
    primitive = document["meshes"][0]["primitives"][0]
    assert primitive["mode"] == 0 and set(primitive["attributes"]) == {
        "POSITION",
        "COLOR_0",
        "_RADIUS",
    }
    translation = np.array(document["nodes"][0]["translation"])
    # World position = node translation (float64 in JSON) + float32 local position.
    np.testing.assert_allclose(arrays["POSITION"] + translation, positions, rtol=0,
                               atol=TOL.points_m)
    np.testing.assert_allclose(arrays["COLOR_0"], colors, rtol=TOL.float32_storage)
    np.testing.assert_allclose(arrays["_RADIUS"][:, 0], radii, rtol=TOL.float32_storage)
    accessor = document["accessors"][primitive["attributes"]["POSITION"]]
    np.testing.assert_array_equal(accessor["min"], arrays["POSITION"].min(axis=0))
    np.testing.assert_array_equal(accessor["max"], arrays["POSITION"].max(axis=0))


def test_glb_is_deterministic_and_clips_colours(tmp_path):
    positions, colors, radii = particles()
    colors[0] = [2.0, -0.5, 0.5, 1.0]
    assert write_glb(tmp_path / "a.glb", positions, colors, radii) == 2
    write_glb(tmp_path / "b.glb", positions, colors, radii)
    assert (tmp_path / "a.glb").read_bytes() == (tmp_path / "b.glb").read_bytes()
    _, arrays = read_glb(tmp_path / "a.glb")
    np.testing.assert_array_equal(arrays["COLOR_0"][0], [1.0, 0.0, 0.5, 1.0])


def test_glb_rejects_bad_input(tmp_path):
    positions, colors, radii = particles()
    with pytest.raises(ValueError):
        write_glb(tmp_path / "x.glb", positions[:0], colors[:0], radii[:0])
    with pytest.raises(ValueError):
        write_glb(tmp_path / "x.glb", positions, colors[:, :3], radii)
    positions[3, 1] = np.nan
    with pytest.raises(ValueError):
        write_glb(tmp_path / "x.glb", positions, colors, radii)


VALIDATE_JS = """
const fs = require('fs');
const validator = require(process.argv[1]);
validator.validateBytes(new Uint8Array(fs.readFileSync(process.argv[2])))
  .then((report) => console.log(JSON.stringify(report.issues)))
  .catch((error) => { console.error(String(error)); process.exit(2); });
"""


def validator_module() -> Path:
    _, modules = need_node_package("gltf-validator/package.json", "the Khronos glTF validator")
    return modules / "gltf-validator"


@pytest.mark.slow  # a Node checker (the Khronos glTF validator)
@pytest.mark.parametrize(("n", "offset"), [(1, 0.0), (300, 1e5)])
def test_khronos_validator_reports_no_errors(tmp_path, n, offset):
    module = validator_module()
    positions, colors, radii = particles(n=n, offset=offset, seed=n)
    colors[0, 0] = 5.0  # out of range on purpose: the writer must clip it
    write_glb(tmp_path / "p.glb", positions, colors, radii)
    result = subprocess.run(
        ["node", "-e", VALIDATE_JS, str(module), str(tmp_path / "p.glb")],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    issues = json.loads(result.stdout)
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]
