"""The six-way eye pass: the colour eye pass itself (its sprites, sort, camera and kernel) with
its SIXWAY define, six unit lights per frame written through two render targets at once."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import moderngl
import numpy as np

from cloudbake.scene import Cloud, default_sun
from cloudbake.shading.colors import display_opacity, lit_colors
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import Camera


def unit_scatter(cloud: Cloud, params: ModelParams) -> np.ndarray:
    """(n,) L_k / I_k under a unit grey light, untinted: the model's a·τ·γ/(4π) (colors.py)."""
    untinted = replace(cloud, tint=np.ones_like(cloud.tint))
    unit = replace(default_sun(), color=np.ones(3))
    return lit_colors(untinted, [unit], np.ones((1, len(cloud))), params)[0, :, 0]


class SixWayEyePass(EyePass):
    """Draws frames of one cloud's six-way maps from each frame's I_k of its six lights.

    The eye pass's Ambient buffer (binding 1) holds, per frame, two premultiplied vec4s per
    particle: (+x, +y, +z, a) and (−x, −y, −z, a); the shaders' SIXWAY variant writes them to
    the framebuffer's two colour attachments with the same kernel and blending.
    """

    defines = {"SIXWAY": 1}

    def __init__(self, ctx: moderngl.Context, cloud: Cloud, params: ModelParams):
        super().__init__(ctx, cloud, [], np.zeros((0, len(cloud), 3)), params)
        opacity = display_opacity(cloud, params)
        #: L_k·a / I_k: a particle's premultiplied value per unit of transmittance
        self.scatter = unit_scatter(cloud, params) * opacity
        self._six = np.zeros((self.n, 2, 4), dtype="f4")
        self._six[:, :, 3] = opacity[:, None]
        self._buffers[1].release()
        self._buffers[1] = ctx.buffer(reserve=max(32 * self.n, 32))

    def draw_maps(self, camera: Camera, targets: Sequence[tuple[moderngl.Framebuffer, tuple]],
                  transmittance: np.ndarray, phases: np.ndarray) -> None:
        """One frame through `camera` into each (two-attachment framebuffer, viewport).

        transmittance: (6, n) I_k of each light (AXES order); phases: (6,) p(θ) of each light
        for this camera (orthographic: one value per frame).
        """
        lit = (np.asarray(transmittance, dtype=np.float64) * self.scatter
               * np.asarray(phases, dtype=np.float64)[:, None])  # (6, n), premultiplied
        self._six[:, :, :3] = lit.T.reshape(self.n, 2, 3)
        if self.n:
            self._buffers[1].write(self._six.tobytes())
        self.draw(camera, targets)
