"""A float RGBA render target: create, clear, draw into, read back top-down, release.

Every render of cloudbake (the bake's atlas, the benchmarks' frames, the tests' tiles) goes
into one of these: float32 RGBA, so premultiplied colours above 1 and alphas near 0 keep their
precision, and one place knows that GL rows run bottom-up.
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.gl.context import release_framebuffer


class FloatTarget:
    """A (width, height) float32 RGBA texture attached to a framebuffer of its own (`dtype`
    "f2" or "f1" for half float or 8-bit texels; read() still returns float32)."""

    def __init__(self, ctx: moderngl.Context, width: int, height: int | None = None,
                 dtype: str = "f4"):
        self.ctx = ctx
        self.width, self.height = int(width), int(width if height is None else height)
        self.texture = ctx.texture((self.width, self.height), 4, dtype=dtype)
        self.fbo = ctx.framebuffer(color_attachments=[self.texture])

    @property
    def size(self) -> tuple[int, int]:
        return self.width, self.height

    def use(self) -> None:
        self.fbo.use()

    def clear(self, rgba: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)) -> None:
        """Every texel of the target to `rgba` (and make it the one drawn into)."""
        self.fbo.use()
        self.fbo.clear(*rgba)

    def read(self, *, bottom_up: bool = False) -> np.ndarray:
        """(height, width, 4) float32; row 0 is the top row unless `bottom_up` (GL's order)."""
        raw = self.fbo.read(components=4, dtype="f4")
        pixels = np.frombuffer(raw, dtype=np.float32).reshape(self.height, self.width, 4)
        return pixels if bottom_up else np.ascontiguousarray(np.flipud(pixels))

    def read_view(self, dtype: str = "f4") -> np.ndarray:
        """(height, width, 4) float32, row 0 on top, as a view of the read-back buffer seen
        upside down (a negative row stride, not a copy: an atlas is 256 MiB at 4096²); the
        image writers read such a view as it is.

        dtype "f2": half floats, converted by the GL as it reads back, the values of numpy's
        astype(float16) bit for bit (round to nearest even; tests/test_gl_target.py),
        in a third of numpy's time: what the EXR stores, without converting it on the host.
        """
        pixels = np.empty((self.height, self.width, 4), dtype=np.dtype(dtype))
        self.fbo.read_into(pixels, components=4, dtype=dtype)
        return np.flipud(pixels)

    def finish(self) -> None:
        """Wait until every draw into the target is done (reads one texel back)."""
        self.fbo.read(viewport=(0, 0, 1, 1), components=4, dtype="f4")

    def release(self) -> None:
        release_framebuffer(self.ctx, self.fbo, self.texture)

    def __enter__(self) -> FloatTarget:
        return self

    def __exit__(self, *exc) -> None:
        self.release()
