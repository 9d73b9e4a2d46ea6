"""KTX 2.0 files (Khronos KTX File Format Specification 2.0): header, index, level index,
Data Format Descriptor (Khronos Data Format Specification 1.3, basic descriptor block),
key/value data and the mip levels, smallest first (§3.9), with optional zstd supercompression
(scheme 2, §3.12.2).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence

from cloudbake import __version__

IDENTIFIER = b"\xabKTX 20\xbb\r\n\x1a\n"
SUPERCOMPRESSION_NONE, SUPERCOMPRESSION_ZSTD = 0, 2
_HEADER = struct.Struct("<9I")  #: vkFormat … supercompressionScheme (§3.2)
_INDEX = struct.Struct("<4I2Q")  #: dfd offset, length, kvd offset, length, sgd offset, length
_LEVEL = struct.Struct("<3Q")  #: byteOffset, byteLength, uncompressedByteLength (§3.6)
#: Khronos Data Format Specification §5.6 colour models, §5.8 transfer functions, §5.13 flags.
DF_MODEL = {"bc4": 131, "bc7": 134, "astc": 162, "uastc": 166}
DF_PRIMARIES_BT709 = 1
DF_TRANSFER = {"linear": 1, "srgb": 2}
DF_FLAG_ALPHA_PREMULTIPLIED = 1
#: The one sample's channel id: BC4, BC7 and ASTC data are channel 0; UASTC RGBA is 3 (§5.18).
DF_CHANNEL = {"bc4": 0, "bc7": 0, "astc": 0, "uastc": 3}
_ZSTD_LEVEL = 19


def data_format_descriptor(codec: str, block: tuple[int, int], colour: str,
                           premultiplied: bool, block_bytes: int = 16) -> bytes:
    """The DFD: its total size, then one basic descriptor block with one sample: the whole
    block of `block_bytes`."""
    bw, bh = block
    words = [
        0,  # vendorId 0 (Khronos) | descriptorType 0 (basic)
        2 | (24 + 16) << 16,  # versionNumber 2 (KDFS 1.3) | descriptorBlockSize
        DF_MODEL[codec] | DF_PRIMARIES_BT709 << 8 | DF_TRANSFER[colour] << 16
        | (DF_FLAG_ALPHA_PREMULTIPLIED if premultiplied else 0) << 24,
        (bw - 1) | (bh - 1) << 8,  # texelBlockDimension0..3, each minus one
        block_bytes, 0,  # bytesPlane0 = bytes a block, planes 1..7 unused
        0 | (8 * block_bytes - 1) << 16 | DF_CHANNEL[codec] << 24,  # bitOffset 0, bitLength − 1
        0,  # samplePosition 0, 0, 0, 0
        0, 0xFFFFFFFF,  # sampleLower, sampleUpper
    ]
    return struct.pack(f"<{len(words) + 1}I", 4 * (len(words) + 1), *words)


def _key_values(pairs: dict[str, str]) -> bytes:
    """Key/value data, sorted by key, each entry padded to 4 bytes (§3.11)."""
    out = b""
    for key in sorted(pairs):
        entry = key.encode() + b"\0" + pairs[key].encode() + b"\0"
        out += struct.pack("<I", len(entry)) + entry + b"\0" * (-len(entry) % 4)
    return out


def _align(offset: int, step: int) -> int:
    return -(-offset // step) * step


def ktx2_bytes(vk_format: int, width: int, height: int, levels: Sequence[bytes], dfd: bytes,
               supercompression: int = SUPERCOMPRESSION_NONE, block_bytes: int = 16) -> bytes:
    """A whole 2D KTX2 file: `levels` are the blocks of level 0, 1, … (uncompressed)."""
    stored = list(levels)
    if supercompression == SUPERCOMPRESSION_ZSTD:
        import zstandard

        compressor = zstandard.ZstdCompressor(level=_ZSTD_LEVEL, write_content_size=True)
        stored = [compressor.compress(data) for data in levels]
    kvd = _key_values({"KTXwriter": f"cloudbake {__version__}", "KTXorientation": "rd"})
    dfd_offset = len(IDENTIFIER) + _HEADER.size + _INDEX.size + _LEVEL.size * len(levels)
    kvd_offset = dfd_offset + len(dfd)
    offset = kvd_offset + len(kvd)
    # Levels, smallest first; each on a boundary of lcm(block size, 4) (§3.9.7), unless
    # supercompressed (then 1).
    step = 1 if supercompression else math.lcm(block_bytes, 4)
    placed: dict[int, int] = {}
    body = b""
    for m in reversed(range(len(stored))):
        start = _align(offset + len(body), step)
        body += b"\0" * (start - offset - len(body)) + stored[m]
        placed[m] = start
    header = _HEADER.pack(vk_format, 1, width, height, 0, 0, 1, len(levels), supercompression)
    index = _INDEX.pack(dfd_offset, len(dfd), kvd_offset, len(kvd), 0, 0)
    level_index = b"".join(_LEVEL.pack(placed[m], len(stored[m]), len(levels[m]))
                           for m in range(len(levels)))
    return IDENTIFIER + header + index + level_index + dfd + kvd + body


def ktx2_header(data: bytes) -> dict:
    """{format (VkFormat), width, height, levels, bytes (the end of its last level)};
    ValueError where it is not a KTX2 file."""
    if len(data) < 80 or data[:12] != IDENTIFIER:
        raise ValueError("not a KTX2 file")
    header = _HEADER.unpack_from(data, 12)
    count = max(1, header[7])
    if len(data) < 80 + _LEVEL.size * count:
        raise ValueError("its level index is cut short")
    ends = [sum(_LEVEL.unpack_from(data, 80 + _LEVEL.size * m)[:2]) for m in range(count)]
    return {"format": header[0], "width": header[2], "height": header[3], "levels": count,
            "bytes": max(ends)}


def read_levels(data: bytes) -> list[bytes]:
    """The (uncompressed) bytes of each level of a KTX2 file, level 0 first."""
    if data[:12] != IDENTIFIER:
        raise ValueError("not a KTX2 file")
    header = _HEADER.unpack_from(data, 12)
    count, scheme = max(1, header[7]), header[8]
    levels = []
    for m in range(count):
        offset, length, _ = _LEVEL.unpack_from(data, 80 + _LEVEL.size * m)
        stored = data[offset : offset + length]
        if scheme == SUPERCOMPRESSION_ZSTD:
            import zstandard

            stored = zstandard.ZstdDecompressor().decompress(stored)
        elif scheme != SUPERCOMPRESSION_NONE:
            raise ValueError(f"KTX2 supercompression scheme {scheme} is not supported")
        levels.append(stored)
    return levels
