"""The issue's quality targets on the bundled cumulus, baked by default: BC7 ≥ 42 dB, ASTC 6×6
≥ 38 dB (PSNR of premultiplied RGBA over the frames' content against the float atlas, level 0
decoded by texture2ddecoder). UASTC's is measured by `bench --bake` (its 4096² encode takes a
minute here)."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.images import srgb_encode
from cloudbake.bench.textures import _baked, _content_mask, _decode, _quality
from cloudbake.textures.formats import FORMATS, texture_file
from cloudbake.textures.write import make_chain, write_textures

# slow: the bundled cumulus's default 4096² bake, BC7- and ASTC-encoded whole (~35 s)
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cumulus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("quality")
    image, manifest = _baked("cumulus", folder)
    tile = manifest["cloudbake"]["tile"]
    return folder, image, manifest, make_chain(image, tile["cell"], tile["gutter"])


@pytest.mark.parametrize("name,target", [("dds-bc7", 42.0), ("ktx2-astc", 38.0)])
def test_psnr_target_on_the_bundled_cumulus(cumulus, name, target):
    folder, image, manifest, chain = cumulus
    write_textures(folder, "atlas", chain, [FORMATS[name]], "srgb")
    h, w = image.shape[:2]
    decoded = _decode(folder / texture_file("atlas", FORMATS[name]), name, w, h)
    quality = _quality(decoded, image, _content_mask(manifest, h, w), flip=False)
    print(f"{name}: {quality}")  # HDR-FLIP: bench --bake (a minute of one core here)
    assert quality["psnr_db"] >= target and quality["rel_rms"] < 0.05


def test_quality_measure_on_known_errors():
    """The PSNR of a uniform error e is −20·log10(e); rel RMS of a zero image is 1."""
    rng = np.random.default_rng(5)
    reference = rng.uniform(0.2, 0.8, (32, 32, 4)).astype(np.float32)
    reference[..., :3] *= reference[..., 3:]
    mask = np.ones((32, 32), dtype=bool)
    codes = np.concatenate([srgb_encode(reference[..., :3]), reference[..., 3:]], axis=-1)
    shifted = np.rint(np.clip(codes + 4 / 255, 0, 1) * 255).astype(np.uint8)
    exact = np.rint(codes * 255) / 255
    expected = -10 * np.log10(np.mean((shifted / 255 - codes) ** 2))
    assert _quality(shifted, reference, mask)["psnr_db"] == pytest.approx(expected)
    assert _quality(np.zeros_like(shifted), reference, mask)["rel_rms"] == pytest.approx(1.0)
    assert _quality(np.rint(exact * 255).astype(np.uint8), reference, mask)["psnr_db"] > 50
