"""Headless OpenGL through EGL: the only place cloudbake creates a context.

Mesa's llvmpipe serves where there is no GPU; an NVIDIA EGL device serves where there is one.
"""

from __future__ import annotations

import functools

import moderngl

from cloudbake.errors import CloudbakeError
from cloudbake.interrupt import exit_at_once_if_interrupted

#: Compute shaders, SSBOs and float blending: GL 4.3 core (llvmpipe has 4.5, NVIDIA 4.6).
REQUIRED_GL = 430


class GLError(RuntimeError):
    """A GL call left an error pending: a bug in cloudbake, never the user's input."""


def create_context() -> moderngl.Context:
    """A standalone EGL context; raises CloudbakeError if none can be made."""
    exit_at_once_if_interrupted()  # a GL context cut short mid-render can crash the teardown
    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", require=REQUIRED_GL)
    except Exception as exc:  # noqa: BLE001 - EGL reports many different failures
        raise CloudbakeError(
            f"cannot create a headless OpenGL {REQUIRED_GL // 100}.{REQUIRED_GL % 100 // 10} "
            f"context through EGL ({exc}); install the Mesa EGL libraries "
            "(apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri) or an NVIDIA driver"
        ) from exc
    return ctx


@functools.lru_cache(maxsize=1)
def shared_context() -> moderngl.Context:
    """The process-wide context (creating one costs ~0.3 s on llvmpipe)."""
    return create_context()


def check_error(ctx: moderngl.Context, where: str) -> None:
    """Raise GLError if a GL error is pending (ctx.error reads and clears it)."""
    err = ctx.error
    if err != "GL_NO_ERROR":
        raise GLError(f"{err} after {where}")


def renderer_info(ctx: moderngl.Context) -> dict[str, str]:
    """Vendor, renderer and version strings, for reports and benchmark tables."""
    return {
        "vendor": ctx.info["GL_VENDOR"],
        "renderer": ctx.info["GL_RENDERER"],
        "version": ctx.info["GL_VERSION"],
    }


def release_framebuffer(ctx: moderngl.Context, fbo: moderngl.Framebuffer, *textures) -> None:
    """Release a framebuffer (and its textures) without leaving moderngl pointing at it.

    moderngl re-binds the last framebuffer used whenever it makes a new one; once that one is
    released the re-bind is GL_INVALID_OPERATION. So a 1×1 framebuffer kept for the context's
    life is bound first.
    """
    parking = ctx.extra.get("cloudbake_parking") if isinstance(ctx.extra, dict) else None
    if parking is None:
        parking = ctx.framebuffer(color_attachments=[ctx.renderbuffer((1, 1))])
        ctx.extra = {**(ctx.extra or {}), "cloudbake_parking": parking}
    parking.use()
    fbo.release()
    for texture in textures:
        texture.release()
