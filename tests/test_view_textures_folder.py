"""`cloudbake view --texture`: which texture files the page may load, each checked before any
server starts (one line on stderr, exit 1, as for a missing image or depth map).

(The page drawing them: tests/test_view_textures.py.)
"""

from __future__ import annotations

import shutil
import struct

import pytest

from cloudbake.view.bake_folder import read_bake_folder, scene_description
from tests.test_view_cli import _fails_cleanly, _view
from tests.view_page import tiny_bake


@pytest.fixture(scope="module")
def bake(tmp_path_factory):
    return tiny_bake(tmp_path_factory.mktemp("textured"), particles=3, frames=2,
                     texture=["ktx2-bc7", "dds-bc7"])


@pytest.fixture
def copy(bake, tmp_path):
    return shutil.copytree(bake, tmp_path / "bake")


def test_png_reads_no_texture_and_auto_offers_every_one(bake):
    (plain,) = read_bake_folder(bake).atlases
    assert plain.textures == {}
    assert not [f for f in read_bake_folder(bake).files() if f.endswith((".ktx2", ".dds"))]
    folder = read_bake_folder(bake, "auto")
    (atlas,) = folder.atlases
    assert atlas.textures == {"ktx2-bc7": {"image": "cumulus/atlas.ktx2", "sixway": None},
                              "dds-bc7": {"image": "cumulus/atlas.dds", "sixway": None}}
    assert {"cumulus/atlas.ktx2", "cumulus/atlas.dds"} <= set(folder.files())
    scene = scene_description(folder, sky_size=8)
    assert scene["texture"] == "auto"
    assert scene["atlases"][0]["textures"]["dds-bc7"]["image"] == "bake/cumulus/atlas.dds"


def test_a_format_the_bake_has_not(bake):
    _fails_cleanly(_view(bake, "--texture", "ktx2-astc"), "no ktx2-astc texture",
                   "--texture ktx2-astc", "atlas.json")


def test_an_unknown_texture_is_a_usage_error(bake):
    result = _view(bake, "--texture", "bc9")
    assert result.exit_code == 2
    assert "auto" in result.output and "ktx2-uastc" in result.output


def test_a_missing_texture(copy):
    path = copy / "cumulus" / "atlas.ktx2"
    path.unlink()
    _fails_cleanly(_view(copy, "--texture", "ktx2-bc7"), "ktx2-bc7", "missing", str(path))
    _fails_cleanly(_view(copy, "--texture", "auto"), "missing", str(path))
    # png does not read it
    assert read_bake_folder(copy).atlases[0].textures == {}


@pytest.mark.parametrize(("name", "offset"), [("atlas.ktx2", 20), ("atlas.dds", 16)])
def test_a_texture_of_the_wrong_size(copy, name, offset):
    """pixelWidth (KTX 2.0 §3.2) or DDS_HEADER.dwWidth halved: another atlas' texture."""
    path = copy / "cumulus" / name
    data = bytearray(path.read_bytes())
    width = struct.unpack_from("<I", data, offset)[0]
    struct.pack_into("<I", data, offset, width // 2)
    path.write_bytes(bytes(data))
    texture = "ktx2-bc7" if name.endswith("ktx2") else "dds-bc7"
    _fails_cleanly(_view(copy, "--texture", texture), f"it is {width // 2}×", f"atlas {width}×",
                   str(path))


def test_a_texture_cut_short(copy):
    path = copy / "cumulus" / "atlas.dds"
    path.write_bytes(path.read_bytes()[:-100])
    _fails_cleanly(_view(copy, "--texture", "dds-bc7"), "cut short", str(path))


def test_a_texture_of_another_format(copy):
    (copy / "cumulus" / "atlas.ktx2").write_bytes(b"not a texture at all")
    _fails_cleanly(_view(copy, "--texture", "ktx2-bc7"), "cannot read", "not a KTX2 file")


def test_a_texture_of_another_block_format(copy):
    """vkFormat (KTX 2.0 §3.2) 145, BC7 UNORM, where the manifest declares the sRGB atlas."""
    path = copy / "cumulus" / "atlas.ktx2"
    data = bytearray(path.read_bytes())
    struct.pack_into("<I", data, 12, 145)
    path.write_bytes(bytes(data))
    _fails_cleanly(_view(copy, "--texture", "ktx2-bc7"), "its format is 145, not 146", str(path))
