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

from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light.buffer import splat_colors_factor
from cloudbake.shading.light.upload import SortedParticles
from cloudbake.shading.model import ModelParams
from cloudbake.shading.phase import phase

#: Octaves i ≥ 1 and the through pass (light/through.py) use a light buffer this many times
#: coarser than L, but at least MIN_OCTAVE_BUFFER texels (and at most L): light scattered more
#: than once varies slowly, and on llvmpipe a 64² pass costs ~0.4× a 256² one at 2000
#: particles (README, "Multiple scattering by octaves").
OCTAVE_BUFFER_DIVISOR = 4
MIN_OCTAVE_BUFFER = 16


def octave_buffer(params: ModelParams, octave: int) -> int:
    """The light-buffer side of octave `octave`'s light pass (L for octave 0 and every other
    model; L / OCTAVE_BUFFER_DIVISOR, within [MIN_OCTAVE_BUFFER, L], for octaves i ≥ 1)."""
    size = int(params.light_buffer)
    if octave == 0 or params.model != "octaves":
        return size
    return min(size, max(MIN_OCTAVE_BUFFER, size // OCTAVE_BUFFER_DIVISOR))


def pass_params(params: ModelParams, octave: int) -> ModelParams:
    """`params` with octave `octave`'s light-buffer side (itself where that is L)."""
    size = octave_buffer(params, octave)
    return params if size == params.light_buffer else dataclasses.replace(params,
                                                                         light_buffer=size)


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


def depth_weights(through: np.ndarray, params: ModelParams) -> np.ndarray:
    """(n,) 1 − T_k^β: what octaves i ≥ 1 keep of aⁱ, T_k the transmittance of the whole
    cloud along the light through particle k (light/through.py); 1 where β is not set.

    Light scattered twice or more grows with optical depth (≈ D_k for a thin cloud, where
    1 − T^β ≈ β·D_k), while the octaves' light passes read ~1 there: unweighted, they would
    add aⁱ of the single scattering to the faintest wisp.
    """
    if params.octave_depth is None:
        return np.ones_like(np.asarray(through, dtype=np.float64))
    return -np.expm1(params.octave_depth * np.log(np.clip(through, 1e-30, 1.0)))


def octave_lobes(cloud: Cloud, light: Light, params: ModelParams, values: np.ndarray,
                 through: np.ndarray | None) -> list[np.ndarray]:
    """The eye pass's rows of one light, (n, 3) per octave: octave i's light L_k,i from its
    transmittances `values[i]`, times aⁱ·depth_weights(`through`) for i ≥ 1 (no depth weight
    where `through` is None)."""
    depth = np.ones(len(cloud)) if through is None else depth_weights(through, params)
    rows = []
    for octave in range(len(values)):
        lit = lit_colors(cloud, [light], values[octave][None], params)[0]
        rows.append((octave_weight(params, octave) * depth)[:, None] * lit if octave else lit)
    return rows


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
