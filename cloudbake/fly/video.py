"""OUT/flight.mp4: the frames as H.264 through PyAV (FFmpeg's libx264, carried by PyAV's wheels)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cloudbake.errors import CloudbakeError

FPS = 24
#: Options that keep the file the same from run to run (no encoder or muxer stamps).
_BITEXACT = {"fflags": "+bitexact"}


def check_video_size(width: int, height: int) -> None:
    """H.264 in yuv420p halves the chroma both ways: refuse an odd side."""
    if width % 2 or height % 2:
        raise CloudbakeError(f"H.264 needs an even frame size, not {width}x{height} "
                             "(use --size with even numbers, or --no-video)")


class VideoWriter:
    """Append (height, width, 3) uint8 sRGB frames; close() finishes the file."""

    def __init__(self, path: Path, width: int, height: int, fps: int = FPS):
        try:
            import av
        except ImportError:  # pragma: no cover - av is a dependency; a broken install
            raise CloudbakeError("writing flight.mp4 needs PyAV (pip install av), or pass "
                                 "--no-video") from None
        check_video_size(width, height)
        self._container = av.open(str(path), mode="w", options=_BITEXACT)
        self._stream = self._container.add_stream("libx264", rate=fps)
        self._stream.width, self._stream.height = width, height
        self._stream.pix_fmt = "yuv420p"
        self._stream.options = {"crf": "18", "preset": "veryfast", "threads": "1",
                                "flags": "+bitexact"}
        self._av = av

    def add(self, rgb8: np.ndarray) -> None:
        frame = self._av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb8), format="rgb24")
        # A frame that owns its pixels: the encoder's look-ahead holds frames past this call,
        # and one made from the array alone was seen reading it after it was freed.
        frame = frame.reformat(format="yuv420p")
        for packet in self._stream.encode(frame):
            self._container.mux(packet)

    def close(self) -> None:
        for packet in self._stream.encode():
            self._container.mux(packet)
        self._container.close()
