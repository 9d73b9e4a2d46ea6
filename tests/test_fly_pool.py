"""fly/pool.py: textures reused per power-of-two size, at most IDLE_LIMIT idle (no GL)."""

from __future__ import annotations

from cloudbake.fly.pool import IDLE_LIMIT, TexturePool


def test_pool_reuses_by_size_and_keeps_at_most_32_idle():
    freed = []
    pool = TexturePool(lambda size: object(), freed.append)
    textures = [pool.check_out(64) for _ in range(IDLE_LIMIT + 3)]
    assert pool.made == IDLE_LIMIT + 3
    for texture in textures:
        pool.check_in(texture)
    assert pool.idle(64) == IDLE_LIMIT and len(freed) == 3
    again = pool.check_out(64)
    assert pool.made == IDLE_LIMIT + 3 and again in textures  # reused, not made
    pool.check_out(128)
    assert pool.made == IDLE_LIMIT + 4  # another size is another pool
    assert pool.texels == (IDLE_LIMIT) * 64 * 64 + 128 * 128
