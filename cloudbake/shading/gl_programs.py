"""Shader programs of the shading layer, compiled once per context."""

from __future__ import annotations

from collections.abc import Callable

import moderngl

_CACHE: dict[tuple[int, str], object] = {}


def cached(ctx: moderngl.Context, key: str, build: Callable[[], object]) -> object:
    """build() the first time `key` is asked for on `ctx`, the same object afterwards."""
    slot = (id(ctx), key)
    if slot not in _CACHE:
        _CACHE[slot] = build()
    return _CACHE[slot]
