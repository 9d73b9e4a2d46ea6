"""Each particle's own phase under a perspective camera (the eye pass's EYE_PHASE variant).

Harris & Lastra's eye pass takes θ_l between the direction light l travels and w_k, the unit
vector from particle k towards the eye (shading.md, "Eye pass"). Through an orthographic camera
(the bake's impostor frames) w_k is the camera's `back` for every particle, so the eye pass
takes one p(θ_l) per draw (EyePass._frame_phases). Through a perspective camera (`cloudbake
fly`: direct drawing, impostor captures, screen impostors) w_k differs per particle: inside a
cloud, a puff between the eye and the sun scatters forward and one behind the eye backward.
The vertex shader then works out cos θ_kl = l_dir · normalize(eye − c_k) and evaluates every
lit row's phase itself, from the per-row terms below (shading/phase.py, shading/octaves.py).
"""

from __future__ import annotations

import numpy as np

from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_count
from cloudbake.shading.phase import phase

#: The EYE_PHASE define: which phase function the vertex shader evaluates.
PHASE_KINDS = {"rayleigh": 0, "isotropic": 1, "henyey-greenstein": 2}


def phase_kind(params: ModelParams) -> int:
    """The EYE_PHASE define of params.phase (CloudbakeError, as phase(), for a bad one)."""
    phase(1.0, params)  # the numpy phase's checks: a known name, HG g in (-1, 1)
    return PHASE_KINDS[params.phase]


def row_terms(params: ModelParams, n_lights: int) -> np.ndarray:
    """(n_lights·K, 4) float32: per lit row (light-major, as row_phases), the terms
    (1 − g_i², 1 + g_i², 2·g_i, s_i) of octave i's phase p_i = s_i·p + (1 − s_i)
    (octaves.octave_phase): Henyey–Greenstein with g_i = g·cⁱ (s_i = 1), any other phase with
    s_i = cⁱ; octave 0 (every model but "octaves") is p itself, g_0 = g, s_0 = 1."""
    k = octave_count(params)
    terms = np.zeros((k, 4), dtype=np.float64)
    for octave in range(k):
        scale = params.octave_eccentricity ** octave if octave else 1.0
        if params.phase == "henyey-greenstein":
            g = params.g * scale
            terms[octave] = (1.0 - g * g, 1.0 + g * g, 2.0 * g, 1.0)
        else:
            terms[octave, 3] = scale
    return np.tile(terms, (n_lights, 1)).astype("f4")


def row_directions(light_dirs: np.ndarray, params: ModelParams) -> np.ndarray:
    """(n_lights·K, 3) float32: each lit row's unit light direction (a light's K octaves
    repeat it)."""
    unit = light_dirs / np.linalg.norm(light_dirs, axis=1, keepdims=True)
    return np.repeat(unit, octave_count(params), axis=0).astype("f4")
