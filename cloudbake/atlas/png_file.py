"""atlas.png from rows already Paeth-filtered (by the GL, atlas/gl_pixels.py): the chunks
OpenImageIO writes for images.write_png's settings, and one zlib stream deflated by zlib-ng
in fixed strips on threads (README, "Output").

The strips are independent raw-deflate streams, each ended by a full flush (byte-aligned,
no history carried over) and the last by the final block: concatenated they are one valid
deflate stream (RFC 1951), wrapped in one zlib header and the Adler-32 of all (RFC 1950).
The strips are fixed (STRIP_ROWS), so the bytes never depend on the number of threads. zlib-ng
at level 1 with the run-length strategy gives libpng's size (zlib level 1, Z_RLE, measured on
the default atlas: 1.000×) in half its time.
"""

from __future__ import annotations

import os
import struct
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
from zlib_ng import zlib_ng

from cloudbake.errors import CloudbakeError

STRIP_ROWS = 256  #: rows of filtered data per independently deflated strip
_IDAT_BYTES = 8192  #: IDAT chunk size, as libpng writes them
_UP, _PAETH = 2, 4  #: PNG filter types 2 and 4 (PNG spec, 9.2)
_ZLIB_HEADER = b"\x78\x01"  #: deflate, 32 KiB window, "fastest" level (RFC 1950, 2.2)
#: The chunks OIIO writes between IHDR and IDAT for an 8-bit sRGB RGBA image with no time
#: stamp: sRGB (absolute colorimetric), gAMA 1/2.2, cHRM (Rec. 709), an empty eXIf, oFFs 0, 0.
_OIIO_CHUNKS = ((b"sRGB", bytes.fromhex("03")), (b"gAMA", bytes.fromhex("0000b18f")),
                (b"cHRM", bytes.fromhex("00007a26000080840000fa00000080e8"
                                        "000075300000ea6000003a9800001770")),
                (b"eXIf", bytes.fromhex("4d4d002a00000008000000000000")),
                (b"oFFs", bytes.fromhex("000000000000000000")))
#: What OIIO writes there for a linear grey image: gAMA 1.0, the empty eXIf, oFFs 0, 0.
_OIIO_LINEAR_CHUNKS = ((b"gAMA", bytes.fromhex("000186a0")), *_OIIO_CHUNKS[3:])


def png_threads() -> int:
    """Threads for one PNG's strips: every core, at most one per strip of a 4096-row atlas."""
    return max(1, min(16, os.cpu_count() or 1))


def _chunk(kind: bytes, data: bytes) -> bytes:
    """One PNG chunk: length, type, data, CRC-32 of type and data (PNG spec, 5.3)."""
    crc = zlib_ng.crc32(data, zlib_ng.crc32(kind))
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def _deflate_strip(residuals: np.ndarray, last: bool, kind: int = _PAETH
                   ) -> tuple[bytes, bytes]:
    """(the strip's filtered rows, their raw deflate stream), flushed to a byte boundary;
    `kind` is every row's filter type."""
    h = residuals.shape[0]
    rows = np.empty((h, 1 + residuals[0].size), dtype=np.uint8)
    rows[:, 0] = kind
    rows[:, 1:] = residuals.reshape(h, -1)
    raw = rows.tobytes()
    deflate = zlib_ng.compressobj(1, zlib_ng.DEFLATED, -15, 8, zlib_ng.Z_RLE)
    body = deflate.compress(raw)
    return raw, body + deflate.flush(zlib_ng.Z_FINISH if last else zlib_ng.Z_FULL_FLUSH)


def png_stream(residuals: np.ndarray, threads: int = 1, kind: int = _PAETH) -> bytes:
    """The zlib stream of a PNG's IDAT from (H, W, 4) uint8 Paeth residuals, row 0 on top
    (or any (H, …) uint8 rows filtered by `kind`)."""
    h = residuals.shape[0]
    starts = range(0, h, STRIP_ROWS)
    strips = [(residuals[s : s + STRIP_ROWS], s + STRIP_ROWS >= h, kind) for s in starts]
    if threads > 1 and len(strips) > 1:
        with ThreadPoolExecutor(min(threads, len(strips))) as pool:
            deflated = list(pool.map(lambda strip: _deflate_strip(*strip), strips))
    else:
        deflated = [_deflate_strip(*strip) for strip in strips]
    adler = 1
    for raw, _ in deflated:
        adler = zlib_ng.adler32(raw, adler)
    return _ZLIB_HEADER + b"".join(body for _, body in deflated) + struct.pack(">I", adler)


def write_png_residuals(path: str | Path, residuals: np.ndarray, threads: int = 1) -> None:
    """An 8-bit RGBA PNG from its Paeth residuals (the texels of images.write_png's file)."""
    residuals = np.ascontiguousarray(residuals, dtype=np.uint8)
    h, w, c = residuals.shape
    if c != 4 or h == 0 or w == 0:
        raise ValueError(f"a PNG's residuals are (H, W, 4) uint8, not {residuals.shape}")
    stream = png_stream(residuals, threads)
    parts = [b"\x89PNG\r\n\x1a\n",
             _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)),
             *(_chunk(kind, data) for kind, data in _OIIO_CHUNKS),
             *(_chunk(b"IDAT", stream[i : i + _IDAT_BYTES])
               for i in range(0, len(stream), _IDAT_BYTES)),
             _chunk(b"IEND", b"")]
    _write_file(path, parts)


def write_grey16_png(path: str | Path, codes: np.ndarray, threads: int = 1) -> None:
    """A 16-bit grey, linear PNG (gAMA 1.0, OIIO's other chunks) of (H, W) or (H, W, 1)
    uint16 `codes`, every row Up-filtered: the depth map's depth.png. Up, not Paeth: one
    subtraction instead of numpy's seven passes, for files 9 % larger (measured on the 10k
    cumulus' 4096² depth map: 0.10 s against OIIO's 0.49 s)."""
    codes = np.asarray(codes)
    codes = codes[..., 0] if codes.ndim == 3 else codes
    if codes.dtype != np.uint16 or codes.ndim != 2 or 0 in codes.shape:
        raise ValueError(f"a 16-bit PNG's codes are (H, W) uint16, not {codes.shape} "
                         f"{codes.dtype}")
    h, w = codes.shape
    raw = codes.astype(">u2").view(np.uint8)  # big-endian samples, as PNG stores them
    residuals = raw.copy()
    residuals[1:] -= raw[:-1]  # filter Up, modulo 256 (PNG spec, 9.2)
    stream = png_stream(residuals, threads, _UP)
    parts = [b"\x89PNG\r\n\x1a\n",
             _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)),
             *(_chunk(kind, data) for kind, data in _OIIO_LINEAR_CHUNKS),
             *(_chunk(b"IDAT", stream[i : i + _IDAT_BYTES])
               for i in range(0, len(stream), _IDAT_BYTES)),
             _chunk(b"IEND", b"")]
    _write_file(path, parts)


def _write_file(path: str | Path, parts: list[bytes]) -> None:
    try:
        Path(path).write_bytes(b"".join(parts))
    except OSError as exc:
        raise CloudbakeError(f"cannot write image: {exc.strerror}", file=str(path)) from exc
