"""Shared builders for the fly tests: a small view and one cloud's bounds."""

from __future__ import annotations

import numpy as np

from cloudbake.fly.schedule import CloudBounds
from cloudbake.fly.view import FlyView

WIDTH, HEIGHT = 160, 90


def view(eye, forward=(0.0, 0.0, -1.0), *, fov=60.0, near=0.1, far=1e4) -> FlyView:
    return FlyView(np.asarray(eye, dtype=float), np.asarray(forward, dtype=float),
                   np.array([0.0, 1.0, 0.0]), fov, WIDTH, HEIGHT, near, far)


def bounds(centre, radius) -> CloudBounds:
    c = np.asarray(centre, dtype=float)
    half = radius / np.sqrt(3.0)  # a cube inscribed in the sphere
    return CloudBounds(c, float(radius), c - half, c + half)
