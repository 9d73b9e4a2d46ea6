"""Generated camera paths from the clouds' bounds: orbit, flyby and through (`--path`)."""

from __future__ import annotations

import math

import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.fly.schedule import CloudBounds
from cloudbake.fly.view import FlyView

PATHS = ("orbit", "flyby", "through")
WORLD_UP = np.array([0.0, 1.0, 0.0])
#: Near plane as a fraction of the smallest cloud's radius: small enough that the camera can
#: come close to a cloud before it turns into a screen impostor.
NEAR_FRACTION = 0.02


def generated_views(kind: str, clouds: list[CloudBounds], frames: int, width: int,
                    height: int, fov_y_deg: float) -> list[FlyView]:
    """`frames` views along the path `kind`, looking where the camera goes (orbit: the centre)."""
    if kind not in PATHS:
        raise CloudbakeError(f"unknown path {kind!r} (one of {', '.join(PATHS)})")
    lo = np.min([c.centre - c.radius for c in clouds], axis=0)
    hi = np.max([c.centre + c.radius for c in clouds], axis=0)
    centre, extent = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    near = NEAR_FRACTION * min(c.radius for c in clouds)
    far = 4.0 * extent + 10.0 * max(c.radius for c in clouds)
    steps = np.linspace(0.0, 1.0, frames) if frames > 1 else np.zeros(1)
    if kind == "orbit":
        angles = 2.0 * math.pi * steps * (frames - 1) / max(frames, 1)
        ring = 0.75 * extent
        eyes = [centre + ring * np.array([math.sin(a), 0.0, math.cos(a)]) for a in angles]
        forwards = [centre - e for e in eyes]
    else:
        if kind == "through":
            biggest = max(clouds, key=lambda c: c.radius)
            anchor, half = biggest.centre, 3.0 * biggest.radius
        else:
            anchor, half = centre + np.array([0.0, 0.0, 0.6 * extent]), 0.6 * extent
        start, end = anchor - np.array([half, 0.0, 0.0]), anchor + np.array([half, 0.0, 0.0])
        eyes = [start + t * (end - start) for t in steps]
        forwards = [end - start] * len(eyes)
    return [FlyView(np.asarray(e, dtype=float), f / np.linalg.norm(f), WORLD_UP, fov_y_deg,
                    width, height, near, far) for e, f in zip(eyes, forwards, strict=True)]
