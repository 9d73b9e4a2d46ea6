"""DDS and KTX2 files of each block format, read back by readers we did not write
(tests/texture_readers.py): the containers parse as their specifications say, and the decoded
blocks match the texel codes they encode."""

from __future__ import annotations

import base64

import numpy as np
import pytest

from cloudbake.textures.encode import texel_codes
from cloudbake.textures.formats import FORMATS, level_sizes
from cloudbake.textures.write import make_chain, write_textures
from tests.texture_readers import basis_transcode, decode_blocks, ktx_parse, read_dds

CELL, GUTTER, GRID = 32, 4, 4


def _psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2) / 255.0**2
    return float("inf") if mse == 0 else 10 * np.log10(1.0 / mse)


@pytest.fixture(scope="module")
def tiled() -> np.ndarray:
    """A 4 × 4 grid of 32-px tiles, each a soft disc of its own saturated colour inside its
    content rect (premultiplied), one of them pure red (a channel swap shows)."""
    rng = np.random.default_rng(25)
    size = CELL * GRID
    image = np.zeros((size, size, 4), dtype=np.float32)
    y, x = np.mgrid[0:CELL, 0:CELL] + 0.5
    for row in range(GRID):
        for col in range(GRID):
            r = np.hypot(x - CELL / 2, y - CELL / 2) / (CELL / 2 - GUTTER)
            alpha = np.clip(1.0 - r**2, 0.0, 1.0) * rng.uniform(0.6, 1.0)
            colour = np.array([1.0, 0.0, 0.0]) if row == col == 0 else rng.uniform(0, 1, 3)
            tile = image[row * CELL:(row + 1) * CELL, col * CELL:(col + 1) * CELL]
            tile[..., :3] = alpha[..., None] * colour
            tile[..., 3] = alpha
    return image


@pytest.fixture(scope="module")
def written(tiled, tmp_path_factory):
    folder = tmp_path_factory.mktemp("textures")
    chain = make_chain(tiled, CELL, GUTTER)
    facts = {}
    for colour, stem in (("srgb", "atlas"), ("linear", "data")):
        facts.update(write_textures(folder, stem, chain, list(FORMATS.values()), colour))
    codes = {c: [texel_codes(level, c) for level in chain.levels] for c in ("srgb", "linear")}
    return folder, facts, codes


def test_dds_reads_back_through_openimageio(written):
    folder, facts, codes = written
    levels, attributes = read_dds(folder / "atlas.dds")
    assert attributes["compression"] == "BC7"
    assert "srgb" in attributes["oiio:ColorSpace"].lower()
    assert len(levels) == len(level_sizes(CELL * GRID, CELL * GRID)) == facts["atlas.dds"]["levels"]
    for read, source in zip(levels, codes["srgb"], strict=True):
        assert read.shape == source.shape
        # Misread blocks or channels: ~10 dB; a 4 × 4 level holds 16 unrelated colours.
        assert _psnr(read, source) > (35.0 if read.shape[0] >= 16 else 15.0)
    red = levels[0][14:18, 14:18]  # the centre of the red disc
    assert red[..., 0].min() > 180 and red[..., 1:3].max() < 30  # R stays R
    header = (folder / "atlas.dds").read_bytes()[:148]
    assert header[:4] == b"DDS " and int.from_bytes(header[128:132], "little") == 99
    assert int.from_bytes(header[144:148], "little") == 2  # DDS_ALPHA_MODE_PREMULTIPLIED
    linear = (folder / "data.dds").read_bytes()[128:132]
    assert int.from_bytes(linear, "little") == 98  # BC7_UNORM: linear data


@pytest.mark.parametrize("name,vk_srgb,vk_linear,model,block", [
    ("atlas.ktx2", 146, 145, 134, [3, 3, 0, 0]),
    ("atlas.astc.ktx2", 166, 165, 162, [5, 5, 0, 0]),
])
def test_ktx2_parses_with_ktx_parse_and_decodes(written, tmp_path, name, vk_srgb, vk_linear,
                                                model, block):
    folder, facts, codes = written
    for stem, colour, vk, transfer in (("atlas", "srgb", vk_srgb, 2),
                                       ("data", "linear", vk_linear, 1)):
        parsed = ktx_parse(folder / name.replace("atlas", stem), tmp_path)
        assert (parsed["vkFormat"], parsed["width"], parsed["height"]) == (vk, 128, 128)
        assert parsed["supercompression"] == 0 and parsed["faces"] == 1
        dfd = parsed["dfd"][0]
        assert (dfd["colorModel"], dfd["transferFunction"], dfd["flags"]) == (model, transfer, 1)
        assert dfd["texelBlockDimension"] == block and dfd["bytesPlane"][0] == 16
        assert parsed["kv"]["KTXorientation"] == "rd"
        codec = "bc7" if model == 134 else "astc"
        sizes = level_sizes(128, 128)
        assert len(parsed["levels"]) == len(sizes)
        for level, (w, h), source in zip(parsed["levels"], sizes, codes[colour], strict=True):
            data = base64.b64decode(level["data"])
            bw = block[0] + 1
            assert len(data) == -(-w // bw) * -(-h // bw) * 16 == level["uncompressed"]
            if min(w, h) >= bw:  # the decoder wants whole blocks
                decoded = decode_blocks(codec, data, w, h)
                # Misread blocks or channels: ~10 dB; a 4 × 4 level holds 16 unrelated
                # colours, 6×6 blocks across 8-texel tiles of sharp discs the high 20s.
                floor = 35.0 if codec == "bc7" and w >= 16 else (33.0 if w >= 64 else 15.0)
                assert _psnr(decoded, source) > floor, (name, stem, w)


def test_uastc_parses_and_transcodes_with_three_js_basis(written, tmp_path):
    folder, facts, codes = written
    parsed = ktx_parse(folder / "atlas.uastc.ktx2", tmp_path)
    assert parsed["vkFormat"] == 0 and parsed["supercompression"] == 2  # zstd
    dfd = parsed["dfd"][0]
    assert (dfd["colorModel"], dfd["transferFunction"], dfd["flags"]) == (166, 2, 1)
    assert all(level["uncompressed"] > 0 for level in parsed["levels"])
    for level, floor in ((0, 36.0), (3, 30.0)):  # level 3: 4-texel tiles, sharp rings
        pixels, info = basis_transcode(folder / "atlas.uastc.ktx2", level, tmp_path)
        assert info["uastc"] and info["levels"] == len(level_sizes(128, 128))
        assert _psnr(pixels, codes["srgb"][level]) > floor


def test_written_bytes_are_deterministic(tiled, tmp_path):
    chain = make_chain(tiled, CELL, GUTTER)
    for run in ("a", "b"):
        (tmp_path / run).mkdir()
        write_textures(tmp_path / run, "atlas", chain, list(FORMATS.values()), "srgb")
    for path in (tmp_path / "a").iterdir():
        assert path.read_bytes() == (tmp_path / "b" / path.name).read_bytes(), path.name


def test_gpu_bytes_are_the_blocks_of_every_level(written):
    folder, facts, _ = written
    # 128² → 1² full chain: BC7 blocks 32² + 16² + 8² + 4² + 2² + 1 + 1 + 1 = 1365 + 2 (the
    # 2×2 and 1×1 levels take one block each), 16 bytes each.
    assert facts["atlas.dds"]["gpu_bytes"] == (1024 + 256 + 64 + 16 + 4 + 1 + 1 + 1) * 16
    astc_blocks = sum(-(-w // 6) * -(-h // 6) for w, h in level_sizes(128, 128))
    assert facts["atlas.astc.ktx2"]["gpu_bytes"] == astc_blocks * 16


def test_texel_codes_are_the_curves_of_every_texel():
    """sRGB (IEC 61966-2-1) or linear codes of RGB, linear alpha, empty texels 0."""
    rng = np.random.default_rng(2)
    level = rng.uniform(-0.1, 1.1, (16, 24, 4)).astype(np.float32)
    level[rng.random((16, 24)) < 0.5] = 0.0
    x = np.clip(level.astype(np.float64), 0.0, 1.0)
    srgb = np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)
    alpha = np.rint(x[..., 3] * 255)
    codes = texel_codes(level, "srgb")
    np.testing.assert_array_equal(codes[..., :3], np.rint(srgb[..., :3] * 255))
    np.testing.assert_array_equal(codes[..., 3], alpha)
    np.testing.assert_array_equal(texel_codes(level, "linear"), np.rint(x * 255))
