"""The one GL context: shared, described, and GL errors reported where they happen."""

from __future__ import annotations

import pytest

from cloudbake.gl.context import (
    REQUIRED_GL,
    GLError,
    check_error,
    release_framebuffer,
    renderer_info,
    shared_context,
)

GL_TEXTURE_2D = 0x0DE1  # valid for glBindTexture, but glEnable(GL_TEXTURE_2D) is not core


def test_the_context_is_made_once_and_is_core_4_3_or_later(ctx):
    assert shared_context() is ctx
    assert ctx.version_code >= REQUIRED_GL
    info = renderer_info(ctx)
    assert set(info) == {"vendor", "renderer", "version"} and all(info.values())


def test_a_pending_gl_error_is_raised_naming_where_and_then_cleared(ctx):
    ctx.enable_direct(GL_TEXTURE_2D)  # GL_INVALID_ENUM in a core profile
    with pytest.raises(GLError, match=r"^GL_INVALID_ENUM after the test's glEnable$"):
        check_error(ctx, "the test's glEnable")
    check_error(ctx, "nothing")  # read once, cleared


def test_a_released_framebuffer_leaves_the_next_one_error_free(ctx):
    texture = ctx.texture((4, 4), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[texture])
    fbo.use()
    release_framebuffer(ctx, fbo, texture)
    again = ctx.framebuffer(color_attachments=[ctx.renderbuffer((2, 2))])
    check_error(ctx, "a framebuffer made after a release")
    again.release()
