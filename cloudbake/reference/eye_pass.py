"""An eye-pass oracle: pure numpy, per pixel centre (Harris & Lastra 2001, the eye pass).

Shares no code with eye_pass.py beyond the model's definitions (phase, opacity) and the camera
basis: every pixel composites the particles back to front, rgb' = C·s + (1 − s)·rgb,
a' = s + (1 − s)·a, so alpha = 1 − Π(1 − s). Slow; for small clouds in tests and charts.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import display_opacity
from cloudbake.shading.light.buffer import splat_kernel
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_count, octave_phase
from cloudbake.views.camera import view_basis


def eye_pass_oracle(
    cloud: Cloud,
    lit: np.ndarray,
    params: ModelParams,
    direction: np.ndarray,
    up: np.ndarray,
    size: int,
    *,
    lights: Sequence[Light],
) -> np.ndarray:
    """(size, size, 4) float64 premultiplied RGBA; row j is the j-th pixel row from the bottom.

    The view is the orthographic camera fitted to the cloud's bounding sphere (as
    ortho_view_projection): pixel (i, j) has its centre at ((i + ½)/size·2 − 1)·R along right
    and likewise along up. `lights` give the directions for p(θ_l) (lit holds L_k,l).
    """
    image = np.zeros((size, size, 4))
    n = len(cloud)
    if n == 0:
        return image
    centre, radius = cloud.bounding_sphere()
    w = np.asarray(direction, dtype=np.float64)
    w = w / np.linalg.norm(w)
    right, true_up, _ = view_basis(w, up)
    rel = cloud.positions - centre
    # C_k = ambient·tint + Σ_l L_k,l · p(θ_l), cos θ_l = dot(l_dir, w).
    colour = params.ambient * cloud.tint
    # --model octaves: K rows per light, light-major, octave i with its phase p_i.
    octaves = octave_count(params)
    for index, light in enumerate(lights):
        l_dir = np.asarray(light.direction, dtype=np.float64)
        cos_theta = float(l_dir @ w / np.linalg.norm(l_dir))
        for octave in range(octaves):
            colour = colour + lit[index * octaves + octave] * octave_phase(cos_theta, params,
                                                                            octave)
    peak = display_opacity(cloud, params)
    pixel = radius * ((np.arange(size) + 0.5) / size * 2.0 - 1.0)  # centres, world units
    for k in np.argsort(rel @ w, kind="stable"):  # farthest from the viewer first
        u, v = rel[k] @ right, rel[k] @ true_up
        f = np.hypot(pixel[None, :] - u, pixel[:, None] - v) / max(cloud.radii[k], 1e-300)
        s = (peak[k] * splat_kernel(f))[:, :, None]
        image = np.concatenate([colour[k] * s, s], axis=2) + (1.0 - s) * image
    return image
