"""8-bit texel codes of a level and their blocks in BC7, ASTC 6×6 or UASTC, by the encoders
named in formats.py (each imported only when its format is asked for).

Blocks are independent in all three formats, so only the blocks holding anything are encoded
(gathered into one image, a row of at most _GRID_BLOCKS blocks at a time); every empty block
(all codes 0: premultiplied, nothing there) gets the encoder's own block for zeros. Atlases
are mostly empty: this is most of the speed.
"""

from __future__ import annotations

import functools
import threading

import numpy as np

from cloudbake.atlas.images import srgb8
from cloudbake.textures.formats import TextureFormat, require_encoder

_GRID_BLOCKS = 1024  #: blocks per row of the gathered image (4096 texels of BC7)
#: astcenc's and basisu's quality settings (measured in README, "Engine textures").
ASTC_QUALITY = 10.0  #: astcenc's "fast" preset
UASTC_QUALITY, UASTC_EFFORT = 80, 1


def texel_codes(level: np.ndarray, colour: str) -> np.ndarray:
    """(h, w, 4) uint8 of a linear premultiplied level: colour sRGB-encoded (`colour` "srgb")
    or stored linear ("linear"), alpha linear; all clipped to 0..1 and rounded. A level of
    one channel (h, w, 1) is stored linear in red (what BC4 encodes), the rest 0."""
    level = np.asarray(level, dtype=np.float32)
    codes = np.zeros(level.shape[:2] + (4,), dtype=np.uint8)
    if level.shape[2] == 1:
        codes[..., 0] = _unorm8(level[..., 0])
        return codes
    # Only the texels holding anything (a third of a cloud atlas): empty ones code to 0.
    texels = level.reshape(-1, 4)
    filled = np.flatnonzero((texels != 0.0).any(axis=1))
    values = texels[filled]
    flat = codes.reshape(-1, 4)
    flat[filled, :3] = srgb8(values[:, :3]) if colour == "srgb" else _unorm8(values[:, :3])
    flat[filled, 3] = _unorm8(values[:, 3])
    return codes


def _unorm8(values: np.ndarray) -> np.ndarray:
    return np.rint(np.clip(values, 0.0, 1.0) * 255.0).astype(np.uint8)


def _blocks(codes: np.ndarray, block: tuple[int, int]) -> np.ndarray:
    """(rows, cols, bh, bw, 4) blocks of `codes`, its sides padded by repeating the last
    row and column (the texels past the level's edge are never sampled)."""
    bw, bh = block
    h, w = codes.shape[:2]
    padded = np.pad(codes, ((0, -h % bh), (0, -w % bw), (0, 0)), mode="edge")
    rows, cols = padded.shape[0] // bh, padded.shape[1] // bw
    return padded.reshape(rows, bh, cols, bw, 4).transpose(0, 2, 1, 3, 4)


def encode_level(codes: np.ndarray, fmt: TextureFormat, colour: str, thorough: bool = False
                 ) -> bytes:
    """The level's blocks in row-major order (the layout DDS and KTX2 store).
    `thorough`: every BC7 mode (for the small levels, where tiles shrink to a few blocks)."""
    require_encoder(fmt)
    blocks = _blocks(codes, fmt.block)
    rows, cols = blocks.shape[:2]
    flat = blocks.reshape(rows * cols, -1)
    filled = np.flatnonzero(flat.any(axis=1))
    out = np.empty((rows * cols, fmt.block_bytes), dtype=np.uint8)
    out[:] = np.frombuffer(_zero_block(fmt, colour), dtype=np.uint8)
    if len(filled):
        out[filled] = _encode_gathered(blocks.reshape(rows * cols, *blocks.shape[2:])[filled],
                                       fmt, colour, thorough)
    return out.tobytes()


@functools.cache
def _zero_block(fmt: TextureFormat, colour: str) -> bytes:
    bw, bh = fmt.block
    return _encode_image(np.zeros((bh, bw, 4), dtype=np.uint8), fmt, colour)


def _encode_gathered(blocks: np.ndarray, fmt: TextureFormat, colour: str, thorough: bool
                     ) -> np.ndarray:
    """(n, bh, bw, 4) blocks → (n, block bytes) encoded, as one image of rows of _GRID_BLOCKS blocks
    (the last row padded with empty blocks)."""
    n, bh, bw, _ = blocks.shape
    cols = min(n, _GRID_BLOCKS)
    rows = -(-n // cols)
    grid = np.zeros((rows * cols, bh, bw, 4), dtype=np.uint8)
    grid[:n] = blocks
    image = np.ascontiguousarray(grid.reshape(rows, cols, bh, bw, 4).transpose(0, 2, 1, 3, 4)
                                 .reshape(rows * bh, cols * bw, 4))
    encoded = np.frombuffer(_encode_image(image, fmt, colour, thorough), dtype=np.uint8)
    return encoded.reshape(rows * cols, fmt.block_bytes)[:n]


def _encode_image(image: np.ndarray, fmt: TextureFormat, colour: str, thorough: bool = False
                  ) -> bytes:
    """One image whose sides are whole blocks, encoded: its blocks in row-major order."""
    if fmt.codec == "bc7":
        return _bc7(image, thorough)
    if fmt.codec == "bc4":
        import etcpak

        return etcpak.compress_bc4(image.tobytes(), image.shape[1], image.shape[0])
    if fmt.codec == "astc":
        return _astc(image, fmt.block, colour)
    return _uastc(image, colour)


def _bc7(image: np.ndarray, thorough: bool) -> bytes:
    import etcpak

    params = etcpak.BC7CompressBlockParams()  # bc7enc's defaults: every mode, 64 partitions
    # Errors in RGB, not YCbCr: the measure PSNR takes of stored codes; on the cumulus atlas
    # 2× faster for +0.4 dB (README, "Engine textures").
    params.m_perceptual = False
    if not thorough:
        # Mode 6 alone (RGBA 7.7.7.7 + p-bit, one subset): on the cumulus atlas 2.7× faster
        # for 0.3 dB; small levels (a few blocks a tile, sharp edges) need the other modes.
        params.m_mode_mask, params.m_max_partitions = 1 << 6, 0
    h, w = image.shape[:2]
    return etcpak.compress_bc7(image.tobytes(), w, h, params)


_ASTC = threading.local()  #: astcenc contexts per thread: one encodes one image at a time


def _astc_context(block: tuple[int, int], colour: str):
    """This thread's astcenc context (its set-up builds tables: once per block and profile)."""
    import astc_encoder as astc

    contexts = _ASTC.__dict__.setdefault("contexts", {})
    if (block, colour) not in contexts:
        profile = astc.ASTCProfile.LDR_SRGB if colour == "srgb" else astc.ASTCProfile.LDR
        config = astc.ASTCConfig(profile, *block, 1, ASTC_QUALITY)
        contexts[block, colour] = astc.ASTCContext(config, threads=1)
    return contexts[block, colour]


def _astc(image: np.ndarray, block: tuple[int, int], colour: str) -> bytes:
    import astc_encoder as astc

    h, w = image.shape[:2]
    return _astc_context(block, colour).compress(
        astc.ASTCImage(astc.ASTCType.U8, w, h, 1, image.tobytes()), astc.ASTCSwizzle())


def _uastc(image: np.ndarray, colour: str) -> bytes:
    """UASTC blocks from basisu (through alktx2's KTX2, whose one level we read back)."""
    import alktx2

    from cloudbake.textures.ktx2 import read_levels

    h, w = image.shape[:2]
    ktx = alktx2.encode_raw_mips_to_ktx2(
        [(image.tobytes(), w, h)], True, codec="uastc", quality=UASTC_QUALITY,
        effort=UASTC_EFFORT, srgb=colour == "srgb", linear=colour != "srgb", threads=1,
        check_for_alpha=False, force_alpha=True)
    return read_levels(ktx)[0]
