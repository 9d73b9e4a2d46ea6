"""atlas.exr through OpenEXR's own writer: zip, half RGBA, its scanline blocks compressed on
OpenEXR's threads. Measured against OpenImageIO's writer (which calls the same library) on the
default atlas: a quarter less CPU (README, "Benchmarks"); the same pixels, bytes that depend
on neither the run nor the threads (tests/test_atlas_exr_file.py)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import OpenEXR

from cloudbake.errors import CloudbakeError


def exr_threads() -> int:
    """Threads for one EXR's blocks: every core (OpenEXR's blocks are independent)."""
    return max(1, min(16, os.cpu_count() or 1))


def write_half_exr(path: str | Path, pixels: np.ndarray, threads: int | None = None) -> None:
    """(H, W, 4) float16 RGBA or (H, W, 1) float16 Y (the depth map), row 0 on top (any
    strides), as a zip-compressed scanline EXR."""
    half = np.ascontiguousarray(pixels, dtype=np.float16)
    channels = {"Y": np.ascontiguousarray(half[..., 0])} if half.shape[2] == 1 else {"RGBA": half}
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    try:
        with OpenEXR.File(header, channels,
                          num_threads=exr_threads() if threads is None else threads) as exr:
            exr.write(str(path))
    except (OSError, RuntimeError) as exc:
        raise CloudbakeError(f"cannot write image: {exc}", file=str(path)) from exc
