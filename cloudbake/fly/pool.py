"""Impostor textures shared through a pool per power-of-two size (SkyWorks's
`SkyDynamicTextureManager.cpp`: at most SKYDYNTEXTURE_TEXCACHE_LIMIT = 32 idle per size).

GL-free: the pool is given how to make and free a texture, so its book-keeping is testable.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable
from typing import Generic, TypeVar

#: Idle textures kept per size; a texture checked in beyond this is freed.
IDLE_LIMIT = 32

T = TypeVar("T")


class TexturePool(Generic[T]):
    """check_out(size) reuses an idle texture of that size or makes one; check_in returns it."""

    def __init__(self, make: Callable[[int], T], free: Callable[[T], None],
                 idle_limit: int = IDLE_LIMIT):
        self._make, self._free, self.idle_limit = make, free, idle_limit
        self._idle: dict[int, list[T]] = defaultdict(list)
        self._size_of: dict[int, int] = {}
        self.out = 0
        self.made = 0
        self.texels = 0  #: texels of every texture alive (out or idle)
        self.peak_texels = 0

    def check_out(self, size: int) -> T:
        idle = self._idle[size]
        if idle:
            texture = idle.pop()
        else:
            texture = self._make(size)
            self._size_of[id(texture)] = size
            self.made += 1
            self.texels += size * size
            self.peak_texels = max(self.peak_texels, self.texels)
        self.out += 1
        return texture

    def check_in(self, texture: T) -> None:
        size = self._size_of[id(texture)]
        self.out -= 1
        if len(self._idle[size]) < self.idle_limit:
            self._idle[size].append(texture)
            return
        del self._size_of[id(texture)]
        self.texels -= size * size
        self._free(texture)

    def idle(self, size: int) -> int:
        return len(self._idle[size])

    def release(self) -> None:
        """Free every idle texture (those checked out belong to their holders)."""
        for size, textures in self._idle.items():
            for texture in textures:
                del self._size_of[id(texture)]
                self.texels -= size * size
                self._free(texture)
        self._idle.clear()
