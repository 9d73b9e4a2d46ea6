"""fly/video.py: flight.mp4 decodes (PyAV, FFmpeg) to the frames given, byte-identical from
run to run; an odd size is refused before anything is written."""

from __future__ import annotations

import av
import numpy as np
import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.fly.video import FPS, VideoWriter, check_video_size

WIDTH, HEIGHT, FRAMES = 64, 48, 6


def _frames() -> list[np.ndarray]:
    """Smooth sRGB gradients that move a little each frame (what H.264 keeps well)."""
    y, x = np.mgrid[0:HEIGHT, 0:WIDTH]
    return [np.stack([x * 3 + 6 * k, y * 4, np.full_like(x, 40 + 20 * k)],
                     axis=-1).astype(np.uint8) for k in range(FRAMES)]


def _write(path, frames) -> bytes:
    video = VideoWriter(path, WIDTH, HEIGHT)
    for frame in frames:
        video.add(frame)
    video.close()
    return path.read_bytes()


def test_the_video_decodes_to_the_frames_given(tmp_path):
    frames = _frames()
    _write(tmp_path / "flight.mp4", frames)
    with av.open(str(tmp_path / "flight.mp4")) as container:
        stream = container.streams.video[0]
        assert stream.codec_context.name == "h264"
        assert stream.average_rate == FPS
        decoded = [f.to_ndarray(format="rgb24") for f in container.decode(stream)]
    assert len(decoded) == FRAMES
    for given, got in zip(frames, decoded, strict=True):
        assert got.shape == (HEIGHT, WIDTH, 3)
        # crf 18 through 4:2:0 and back: ~1.9 codes off on average here (measured).
        error = np.abs(got.astype(int) - given.astype(int))
        assert error.mean() < 3.0
    # Each decoded frame is nearer its own input than the next one's (frames kept in order).
    for k in range(FRAMES - 1):
        own = np.abs(decoded[k].astype(int) - frames[k].astype(int)).mean()
        assert own < np.abs(decoded[k].astype(int) - frames[k + 1].astype(int)).mean()


def test_the_same_frames_make_the_same_bytes(tmp_path):
    frames = _frames()
    assert _write(tmp_path / "a.mp4", frames) == _write(tmp_path / "b.mp4", frames)


@pytest.mark.parametrize("size", [(63, 48), (64, 47)])
def test_an_odd_side_is_refused_before_a_file_is_made(tmp_path, size):
    with pytest.raises(CloudbakeError, match=r"even frame size, not \d+x\d+"):
        check_video_size(*size)
    with pytest.raises(CloudbakeError, match="even frame size"):
        VideoWriter(tmp_path / "odd.mp4", *size)
    assert not (tmp_path / "odd.mp4").exists()
    check_video_size(64, 48)  # even: nothing to say
