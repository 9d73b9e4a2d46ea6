"""Shared fixtures. The GL context is made here and nowhere else in the tests."""

from __future__ import annotations

import pytest

from cloudbake.gl.context import shared_context


@pytest.fixture
def ctx():
    """The GL context; fails the test if a GL error is pending before or after it."""
    context = shared_context()
    before = context.error
    assert before == "GL_NO_ERROR", f"GL error pending before the test: {before}"
    context.blend_func = context.ONE, context.ONE_MINUS_SRC_ALPHA
    yield context
    after = context.error
    assert after == "GL_NO_ERROR", f"GL error left pending by the test: {after}"
    context.disable(context.BLEND | context.DEPTH_TEST)
