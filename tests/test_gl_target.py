"""The GL's half-float read-back (FloatTarget.read_view("f2"), what the bake hands atlas.exr)
rounds exactly as numpy's astype(float16), the IEEE conversion (to nearest, ties to even), for
every kind of float32: random bit patterns, ties, subnormal halves, overflow; so an EXR written
from it has the bytes of one written from the float32 read-back."""

from __future__ import annotations

import numpy as np

from cloudbake.atlas.images import write_exr

SIDE = 256


def _through_gl(float_target, values: np.ndarray) -> np.ndarray:
    """`values` (SIDE, SIDE, 4) float32 written into a float target, read back as half."""
    target = float_target(SIDE)
    target.texture.write(np.ascontiguousarray(values[::-1]).tobytes())  # GL rows bottom-up
    return target.read_view("f2")


def _hard_cases(rng) -> np.ndarray:
    """Finite float32 of every kind, (SIDE, SIDE, 4)."""
    n = SIDE * SIDE * 4
    bits = rng.integers(0, 2**32, size=n, dtype=np.uint64).astype(np.uint32)
    random = bits.view(np.float32)
    random = random[np.isfinite(random)]
    # Exactly halfway between two halves (ties), and just either side of them.
    halves = rng.integers(0, 0x7BFF, size=n // 8, dtype=np.uint16).view(np.float16)
    upper = np.nextafter(halves, np.float16(np.inf))
    ties = (halves.astype(np.float32) + upper.astype(np.float32)) / np.float32(2.0)
    near = np.concatenate([ties, np.nextafter(ties, np.float32(0)),
                           np.nextafter(ties, np.float32(np.inf))])
    # Subnormal halves (below 2^-14), tiny values that round to 0, and overflow (> 65504).
    small = (rng.uniform(0, 2.0**-13, n // 8) * rng.choice([1, -1], n // 8)).astype(np.float32)
    tiny = rng.uniform(0, 2.0**-25, n // 16).astype(np.float32)
    large = rng.uniform(65000.0, 70000.0, n // 16).astype(np.float32)
    every = np.concatenate([random, near, small, tiny, large, [0.0, -0.0, 65504.0, 65520.0]])
    return np.resize(every.astype(np.float32), (SIDE, SIDE, 4))


def test_half_read_back_is_numpys_rounding(float_target):
    values = _hard_cases(np.random.default_rng(7))
    read = _through_gl(float_target, values)
    assert read.dtype == np.float16 and read.shape == values.shape
    with np.errstate(over="ignore"):  # above 65504: inf, as the GL makes it
        expected = values.astype(np.float16)
    assert np.array_equal(read.view(np.uint16), expected.view(np.uint16))


def test_exr_from_the_half_read_back_has_the_bytes_of_the_float_one(float_target, tmp_path):
    rng = np.random.default_rng(11)
    alpha = rng.uniform(0.0, 1.0, (SIDE, SIDE, 1)) * (rng.uniform(size=(SIDE, SIDE, 1)) > 0.5)
    values = np.concatenate([rng.uniform(0, 2.0, (SIDE, SIDE, 3)) * alpha, alpha], axis=-1)
    values = values.astype(np.float32)
    target = float_target(SIDE)
    target.texture.write(np.ascontiguousarray(values[::-1]).tobytes())
    write_exr(tmp_path / "float.exr", target.read_view())
    write_exr(tmp_path / "half.exr", target.read_view("f2"))
    assert (tmp_path / "half.exr").read_bytes() == (tmp_path / "float.exr").read_bytes()
