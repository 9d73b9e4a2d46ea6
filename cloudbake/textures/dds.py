"""DDS files with the DX10 header (Microsoft, "DDS programming guide": DDS_HEADER,
DDS_PIXELFORMAT, DDS_HEADER_DXT10): a 2D texture of block-compressed levels, level 0 first,
rows top-down.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

MAGIC = b"DDS "
#: DDS_HEADER.dwFlags: CAPS | HEIGHT | WIDTH | PIXELFORMAT | MIPMAPCOUNT | LINEARSIZE.
_FLAGS = 0x1 | 0x2 | 0x4 | 0x1000 | 0x20000 | 0x80000
_DDPF_FOURCC = 0x4
#: dwCaps: COMPLEX | TEXTURE | MIPMAP.
_CAPS = 0x8 | 0x1000 | 0x400000
_TEXTURE2D = 3  #: D3D10_RESOURCE_DIMENSION_TEXTURE2D
#: DDS_HEADER_DXT10.miscFlags2 (DDS_ALPHA_MODE_*).
ALPHA_MODE = {"straight": 1, "premultiplied": 2}


def dds_bytes(dxgi_format: int, width: int, height: int, levels: Sequence[bytes],
              alpha: str = "premultiplied") -> bytes:
    """A whole DDS file: magic, DDS_HEADER (124 bytes), DDS_HEADER_DXT10 (20), the levels."""
    pixel_format = struct.pack("<2I4s5I", 32, _DDPF_FOURCC, b"DX10", 0, 0, 0, 0, 0)
    header = struct.pack("<7I44s32s5I", 124, _FLAGS, height, width, len(levels[0]), 0,
                         len(levels), b"\0" * 44, pixel_format, _CAPS, 0, 0, 0, 0)
    dx10 = struct.pack("<5I", dxgi_format, _TEXTURE2D, 0, 1, ALPHA_MODE[alpha])
    return MAGIC + header + dx10 + b"".join(levels)
