"""DDS files with the DX10 header (Microsoft, "DDS programming guide": DDS_HEADER,
DDS_PIXELFORMAT, DDS_HEADER_DXT10): a 2D texture of block-compressed levels, level 0 first,
rows top-down.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

from cloudbake.textures.formats import FORMATS, ONE_CHANNEL, level_bytes, level_sizes

MAGIC = b"DDS "
#: DDS_HEADER.dwFlags: CAPS | HEIGHT | WIDTH | PIXELFORMAT | MIPMAPCOUNT | LINEARSIZE.
_FLAGS = 0x1 | 0x2 | 0x4 | 0x1000 | 0x20000 | 0x80000
_DDPF_FOURCC = 0x4
#: dwCaps: COMPLEX | TEXTURE | MIPMAP.
_CAPS = 0x8 | 0x1000 | 0x400000
_TEXTURE2D = 3  #: D3D10_RESOURCE_DIMENSION_TEXTURE2D
#: DDS_HEADER_DXT10.miscFlags2 (DDS_ALPHA_MODE_*).
ALPHA_MODE = {"straight": 1, "premultiplied": 2, "opaque": 3}
#: Bytes of a 4×4 block by DXGI format, from the formats cloudbake writes in DDS.
_BLOCK_BYTES = {code: fmt.block_bytes for fmt in (*FORMATS.values(), *ONE_CHANNEL.values())
                if fmt.container == "dds" for code in (fmt.dxgi_srgb, fmt.dxgi_linear)}


def dds_bytes(dxgi_format: int, width: int, height: int, levels: Sequence[bytes],
              alpha: str = "premultiplied") -> bytes:
    """A whole DDS file: magic, DDS_HEADER (124 bytes), DDS_HEADER_DXT10 (20), the levels."""
    pixel_format = struct.pack("<2I4s5I", 32, _DDPF_FOURCC, b"DX10", 0, 0, 0, 0, 0)
    header = struct.pack("<7I44s32s5I", 124, _FLAGS, height, width, len(levels[0]), 0,
                         len(levels), b"\0" * 44, pixel_format, _CAPS, 0, 0, 0, 0)
    dx10 = struct.pack("<5I", dxgi_format, _TEXTURE2D, 0, 1, ALPHA_MODE[alpha])
    return MAGIC + header + dx10 + b"".join(levels)


def dds_header(data: bytes) -> dict:
    """What a reader checks first: {format (DXGI), width, height, levels, bytes (that its
    levels of 4×4 blocks need)}; ValueError where it is not a DX10 DDS."""
    if len(data) < 148 or data[:4] != MAGIC or data[84:88] != b"DX10":
        raise ValueError("not a DDS file with the DX10 header")
    height, width, _, _, levels = struct.unpack_from("<5I", data, 12)
    dxgi_format = struct.unpack_from("<I", data, 128)[0]
    sizes = level_sizes(width, height)[: max(1, levels)]
    return {"format": dxgi_format, "width": width, "height": height, "levels": len(sizes),
            "bytes": len(MAGIC) + 124 + 20 + sum(
                level_bytes(w, h, (4, 4), _BLOCK_BYTES.get(dxgi_format, 16)) for w, h in sizes)}
