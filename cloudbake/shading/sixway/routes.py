"""Where each frame's six lights get their transmittance I_k from: the two routes.

- exact: six light passes per frame, one along each of its axes (6 × frames passes);
- fast: light passes along a fixed octahedral grid of FAST_GRID² directions over the sphere,
  once per cloud; each axis light takes I_k per particle from the three grid directions around
  it, with the impostor runtime's own triangle weights (views/layouts.py, blend_frames). Its
  error against the exact route is measured in `cloudbake bench --sixway` and bounded in
  tests/test_atlas_relight.py (README, "Relightable frames").
"""

from __future__ import annotations

import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.scene import Cloud, Light
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.model import ModelParams
from cloudbake.views.layouts import make_layout

ROUTES = ("fast", "exact")
#: The fast route's grid: FAST_GRID × FAST_GRID light directions over the whole sphere.
FAST_GRID = 9


def unit_light(direction: np.ndarray) -> Light:
    """A grey light of colour 1 travelling along `direction`: one six-way map's light."""
    d = np.asarray(direction, dtype=np.float64)
    return Light(name="sixway", path="", direction=d / np.linalg.norm(d), color=np.ones(3))


def transmittances(ctx, cloud: Cloud, directions: np.ndarray, params: ModelParams,
                   method: str) -> np.ndarray:
    """(m, n) float32 I_k under a light travelling along each of `directions` (the bake's light
    pass): the fast route keeps FAST_GRID² × 4 bytes per particle."""
    directions = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    out = np.empty((len(directions), len(cloud)), dtype=np.float32)
    for row, d in enumerate(directions):
        out[row] = light_pass(ctx, cloud, unit_light(d), params, method).transmittance
    return out


class ExactRoute:
    """Six light passes per frame: I_k along the frame's own axes."""

    def __init__(self, ctx, cloud: Cloud, params: ModelParams, method: str):
        self.ctx, self.cloud, self.params, self.method = ctx, cloud, params, method

    def frame(self, lights: np.ndarray) -> np.ndarray:
        """(6, n) I_k of the six `lights` (the directions they travel)."""
        return transmittances(self.ctx, self.cloud, lights, self.params, self.method)


class FastRoute:
    """Light passes along a fixed grid of directions; per-particle interpolation between them."""

    def __init__(self, ctx, cloud: Cloud, params: ModelParams, method: str,
                 grid: int = FAST_GRID):
        self.grid = make_layout("octahedral", grid)
        self.values = transmittances(ctx, cloud, self.grid.frame_directions().reshape(-1, 3),
                                     params, method)

    def frame(self, lights: np.ndarray) -> np.ndarray:
        """(6, n) I_k of the six `lights`, each from the three grid directions around it."""
        nodes, weights = self.grid.blend_frames(lights)
        rows = nodes[..., 1] * self.grid.cols + nodes[..., 0]  # (6, 3)
        return np.einsum("lj,ljn->ln", weights.astype(np.float32), self.values[rows])


def make_route(name: str, ctx, cloud: Cloud, params: ModelParams, method: str):
    """The route called `name` (one of ROUTES) for one cloud."""
    if name == "exact":
        return ExactRoute(ctx, cloud, params, method)
    if name == "fast":
        return FastRoute(ctx, cloud, params, method)
    raise CloudbakeError(f"unknown six-way method {name!r}; choose one of {', '.join(ROUTES)}")
