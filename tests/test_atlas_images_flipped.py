"""A GL read-back seen upside down (a negative-stride view, never copied) is written exactly as
the same image made contiguous: the same PNG values and the same EXR and PNG bytes."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.images import png_pixels, write_exr, write_png


def _readback(h: int, w: int, seed: int = 3) -> np.ndarray:
    """As GL returns it (bottom row first): premultiplied RGBA with empty regions to dilate."""
    rng = np.random.default_rng(seed)
    alpha = rng.uniform(0.0, 1.0, (h, w)) * (rng.uniform(size=(h, w)) > 0.4)
    colour = rng.uniform(0.0, 1.0, (h, w, 3)) * alpha[..., None]
    return np.concatenate([colour, alpha[..., None]], axis=-1).astype(np.float32)


@pytest.mark.parametrize("shape", [(64, 48), (37, 20)])  # even sides, then an odd one
@pytest.mark.parametrize("alpha", ["straight", "premultiplied"])
def test_flipped_view_gives_the_values_of_its_copy(shape, alpha):
    view = np.flipud(_readback(*shape))
    assert view.strides[0] < 0
    copy = np.ascontiguousarray(view)
    assert np.array_equal(png_pixels(view, alpha), png_pixels(copy, alpha))


def test_flipped_view_writes_the_bytes_of_its_copy(tmp_path):
    view = np.flipud(_readback(64, 64))
    copy = np.ascontiguousarray(view)
    for name, write in (("a.exr", write_exr), ("a.png", write_png)):
        write(tmp_path / f"view-{name}", view)
        write(tmp_path / f"copy-{name}", copy)
        assert (tmp_path / f"view-{name}").read_bytes() == (tmp_path / f"copy-{name}").read_bytes()
