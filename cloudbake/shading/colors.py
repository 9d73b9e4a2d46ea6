"""Per-particle colours from light-pass transmittances (spec/shading.md, "Light pass", "Eye pass").

Decision: displayColor (cloud.tint) tints the particle's albedo, so it colours both the lit and
the ambient terms.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.light_buffer import particle_opacity
from cloudbake.shading.model import ModelParams


def scatter(cloud: Cloud, params: ModelParams) -> np.ndarray:
    """scatter_k = albedo_k·τ·γ/(4π) per particle (≈ 0.516 with the defaults)."""
    return cloud.albedo * params.extinction * params.solid_angle / (4.0 * np.pi)


def lit_colors(
    cloud: Cloud, lights: Sequence[Light], transmittance: np.ndarray, params: ModelParams
) -> np.ndarray:
    """(n_lights, n, 3) L_k,l = scatter_k · I_k,l · tint_k · light colour."""
    t = np.asarray(transmittance, dtype=np.float64).reshape(len(lights), len(cloud))
    colours = np.array([light.color for light in lights], dtype=np.float64).reshape(-1, 3)
    per_particle = (scatter(cloud, params)[None, :] * t)[:, :, None] * cloud.tint[None, :, :]
    return per_particle * colours[:, None, :]


def display_colors(cloud: Cloud, lit: np.ndarray, params: ModelParams) -> np.ndarray:
    """(n, 3) ambient·tint + Σ_l L_k,l: the view-independent colour (isotropic phase)."""
    return params.ambient * cloud.tint + np.asarray(lit).reshape(-1, len(cloud), 3).sum(axis=0)


def display_opacity(cloud: Cloud, params: ModelParams) -> np.ndarray:
    """(n,) v0·w_k: the splat's peak opacity."""
    return params.splat_peak * particle_opacity(cloud, params)
