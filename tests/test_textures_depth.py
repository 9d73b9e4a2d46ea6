"""`--maps depth --texture`: the depth map as BC4 UNORM (one channel) in the BC7 formats'
containers, checked by readers we did not write: texture2ddecoder (BC4 blocks), Khronos'
ktx-parse (the KTX2 container), the DDS header by its Microsoft layout; the other formats
keep the depth map in depth.exr/png alone (README, "Engine textures")."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.images import read_image
from cloudbake.textures.formats import level_sizes
from cloudbake.textures.ktx2 import read_levels
from tests.texture_readers import ktx_parse

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(scope="module")
def bake(tmp_path_factory):
    out = tmp_path_factory.mktemp("depth") / "out"
    result = run("bake", EXAMPLES / "cumulus.usda", "-o", out, "--frames", "4", "--tile", "64",
                 "--maps", "depth", "--texture", "dds-bc7", "--texture", "ktx2-bc7")
    assert result.exit_code == 0, result.output
    return out / "cumulus"


def _bc4(data: bytes, width: int, height: int) -> np.ndarray:
    """(h, w) float of BC4 blocks, by texture2ddecoder (BGRA out: red is channel 2)."""
    decoder = pytest.importorskip("texture2ddecoder", reason="texture2ddecoder not installed")
    raw = decoder.decode_bc4(data, width, height)
    return np.frombuffer(raw, dtype=np.uint8).reshape(height, width, 4)[..., 2] / 255.0


def test_manifest_declares_the_depth_textures(bake):
    manifest = json.loads((bake / "atlas.json").read_text())
    files = manifest["cloudbake"]["textures"]["files"]
    size = manifest["meta"]["size"]
    blocks = sum(-(-w // 4) * -(-h // 4) for w, h in level_sizes(size["w"], size["h"]))
    for name, fmt in (("depth.dds", "dds-bc7"), ("depth.ktx2", "ktx2-bc7")):
        assert files[name]["format"] == fmt and files[name]["block"] == "BC4_UNORM"
        assert files[name]["color_space"] == "linear" and "(depth + 1) / 2" in \
            files[name]["encoding"]
        assert files[name]["gpu_bytes"] == 8 * blocks  # 8 bytes a BC4 block, every level
        assert (bake / name).is_file()


def test_decoded_bc4_is_the_depth_map(bake):
    """Level 0 of both files, decoded by texture2ddecoder, against depth.exr: each 4×4 block
    within twice what 8 evenly spaced values across the block's own range leave (range / 14,
    the best BC4 can do; twice for an encoder's fit) plus two 8-bit steps (the rounding of the
    input codes, of the 8-bit endpoints and of the decoder's interpolation)."""
    depth = read_image(bake / "depth.exr")[..., 0].astype(np.float64)
    h, w = depth.shape
    want = np.clip((depth + 1.0) / 2.0, 0.0, 1.0)
    dds = (bake / "depth.dds").read_bytes()
    header = struct.unpack_from("<5I", dds, 128)  # DDS_HEADER_DXT10
    assert header[0] == 80 and header[4] == 3  # DXGI_FORMAT_BC4_UNORM, DDS_ALPHA_MODE_OPAQUE
    level0 = dds[148 : 148 + (w // 4) * (h // 4) * 8]
    assert read_levels((bake / "depth.ktx2").read_bytes())[0] == level0  # the same blocks
    got = _bc4(level0, w, h)

    def blocks(a):
        return a.reshape(h // 4, 4, w // 4, 4).transpose(0, 2, 1, 3).reshape(h // 4, w // 4, 16)

    span = np.ptp(blocks(want), axis=-1)
    error = np.abs(blocks(got) - blocks(want)).max(axis=-1)
    assert np.all(error <= 2 * span / 14 + 2 / 255), float((error - 2 * span / 14).max())
    rms = float(np.sqrt(np.mean((2 * (got - want)) ** 2)))
    print(f"BC4 depth: RMS {rms:.4f} radii, worst block {2 * error.max():.4f} radii")
    assert span.max() > 0.05  # the map has relief: a flat one would pass trivially


@pytest.mark.slow  # a Node checker
def test_ktx_parse_reads_bc4(bake, tmp_path):
    parsed = ktx_parse(bake / "depth.ktx2", tmp_path)
    manifest = json.loads((bake / "atlas.json").read_text())
    size = manifest["meta"]["size"]
    assert parsed["vkFormat"] == 139  # VK_FORMAT_BC4_UNORM_BLOCK
    assert (parsed["width"], parsed["height"]) == (size["w"], size["h"])
    (dfd,) = parsed["dfd"]
    assert dfd["colorModel"] == 131 and dfd["bytesPlane"][0] == 8  # KHR_DF_MODEL_BC4
    assert dfd["transferFunction"] == 1 and dfd["flags"] == 0  # linear, not premultiplied
    assert [s["bitLength"] for s in dfd["samples"]] == [63]
    assert len(parsed["levels"]) == len(level_sizes(size["w"], size["h"]))


@pytest.mark.parametrize("name", ["ktx2-astc", "ktx2-uastc"])
def test_a_format_without_one_channel_blocks_keeps_depth_in_its_images(tmp_path, name):
    """Depth is on by default, so an ASTC or UASTC bake must not be refused for it: the
    colour gets its texture, the depth map stays depth.exr/png, and the manifest says so."""
    result = run("bake", EXAMPLES / "cumulus.usda", "-o", tmp_path / "o", "--frames", "4",
                 "--tile", "64", "--maps", "depth", "--texture", name)
    assert result.exit_code == 0, result.output
    folder = tmp_path / "o" / "cumulus"
    names = {p.name for p in folder.iterdir()}
    assert {"depth.exr", "depth.png"} <= names
    assert not {n for n in names if n.startswith("depth.") and n.endswith((".ktx2", ".dds"))}
    files = json.loads((folder / "atlas.json").read_text())["cloudbake"]["textures"]["files"]
    assert files and not [f for f in files if f.startswith("depth")], files
    assert {n for n in names if n.endswith(".ktx2")} == set(files)


def test_depth_textures_are_deterministic(bake, tmp_path):
    out = tmp_path / "again"
    result = run("bake", EXAMPLES / "cumulus.usda", "-o", out, "--frames", "4", "--tile", "64",
                 "--maps", "depth", "--texture", "dds-bc7", "--texture", "ktx2-bc7")
    assert result.exit_code == 0, result.output
    for name in ("depth.dds", "depth.ktx2"):
        assert (out / "cumulus" / name).read_bytes() == (bake / name).read_bytes()


def test_video_memory_counts_the_depth_map(bake):
    """report.json's vram holds each format's atlas and depth map, full chains: for the DDS
    that is the two files' bytes after their headers (the DDS holds every level); for the
    plain outputs RGBA8 and R16 (png), RGBA16F and R16F (exr), level by level."""
    report = json.loads((bake.parent / "report.json").read_text())
    (cloud,) = report["clouds"]
    manifest = json.loads((bake / "atlas.json").read_text())
    w, h = manifest["meta"]["size"]["w"], manifest["meta"]["size"]["h"]
    header = 4 + 124 + 20  # magic, DDS_HEADER, DDS_HEADER_DXT10
    on_disk = sum((bake / name).stat().st_size - header for name in ("atlas.dds", "depth.dds"))
    assert cloud["vram"]["dds-bc7"] == on_disk
    texels = sum(lw * lh for lw, lh in level_sizes(w, h))
    assert cloud["vram"]["png"] == texels * (4 + 2)
    assert cloud["vram"]["exr"] == texels * (8 + 2)
    assert report["vram"]["bytes"]["dds-bc7"] == on_disk
