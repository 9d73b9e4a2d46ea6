"""Multiple scattering by octaves (`--model octaves`; README, "Multiple scattering by octaves").

The standard cheap correction for light scattered many times (Wrenninge, Kulla and Lundqvist,
"Oz: the Great and Volumetric", SIGGRAPH 2013 talk; Hillaire, "Physically based sky,
atmosphere and cloud rendering in Frostbite", 2016): a sum over octaves i = 0 … K−1 of the
single-scattering term, octave i with

- its extinction scaled by bⁱ: in the light buffer a splat of opacity s becomes
  1 − (1 − s)^(bⁱ), the opacity of the same puff with bⁱ times its optical depth;
- its contribution scaled by aⁱ;
- its phase made more isotropic by cⁱ: Henyey–Greenstein asymmetry g·cⁱ, any other phase
  p_i = cⁱ·p + (1 − cⁱ) (a blend towards isotropic, 1 in the eye pass's normalisation).

Each octave is an exact light pass of its own (light/dispatch.py, `octave=i`), its splat colour
taken with its own p_i(0); the eye pass sums L_k,i·p_i(θ) over the octaves as it sums lights
(one row of its lit buffer per light and octave, light-major). Octave 0 is the single-scattering
model itself, so K = 1 is the Harris–Lastra model with the same parameters.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from cloudbake.scene import Cloud
from cloudbake.shading.light.buffer import splat_colors_factor
from cloudbake.shading.light.upload import SortedParticles
from cloudbake.shading.model import ModelParams
from cloudbake.shading.phase import phase


def octave_count(params: ModelParams) -> int:
    """K: the octaves `params` shades with (1 for every model but "octaves")."""
    return int(params.octaves) if params.model == "octaves" else 1


def octave_phase(cos_theta: np.ndarray | float, params: ModelParams, octave: int) -> np.ndarray:
    """p_i(θ): params' phase made more isotropic by cⁱ (HG: g·cⁱ; otherwise a blend)."""
    if octave == 0:
        return phase(cos_theta, params)
    scale = params.octave_eccentricity ** octave
    if params.phase == "henyey-greenstein":
        return phase(cos_theta, dataclasses.replace(params, g=params.g * scale))
    return scale * phase(cos_theta, params) + (1.0 - scale)


def octave_weight(params: ModelParams, octave: int) -> float:
    """aⁱ: the share of octave i in what a particle scatters."""
    return float(params.octave_contribution ** octave) if octave else 1.0


def octave_exponent(params: ModelParams, octave: int) -> float:
    """bⁱ: octave i's optical-depth scale (the light buffer's opacity exponent)."""
    return float(params.octave_extinction ** octave) if octave else 1.0


def octave_colour_factor(cloud: Cloud, params: ModelParams, octave: int) -> np.ndarray:
    """(n,) octave i's light-pass splat colour factor (the splat colour is this × I_k):
    the fitted forward factor f where the model has one, else min(p_i(0)·scatter_k, 1)."""
    if params.model == "octaves" and params.octave_forward is not None:
        return np.full(len(cloud), float(params.octave_forward))
    return splat_colors_factor(cloud, params, float(octave_phase(1.0, params, octave)))


def octave_particles(particles: SortedParticles, cloud: Cloud, params: ModelParams,
                     octave: int) -> SortedParticles:
    """`particles` as octave i's light pass splats them: opacity exponent bⁱ, its colour."""
    if octave == 0 and (params.model != "octaves" or params.octave_forward is None):
        return particles
    colour = octave_colour_factor(cloud, params, octave)[particles.order].astype(np.float32)
    return dataclasses.replace(particles, colour_factor=colour,
                               opacity_exponent=octave_exponent(params, octave))


def row_phases(cos_theta: np.ndarray, params: ModelParams) -> np.ndarray:
    """(n_lights·K,) p_i(θ_l) for every row of the eye pass's lit buffer (light-major)."""
    k = octave_count(params)
    if k == 1:
        return phase(cos_theta, params)
    return np.array([octave_phase(c, params, i) for c in np.atleast_1d(cos_theta)
                     for i in range(k)], dtype=np.float64)
