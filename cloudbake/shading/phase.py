"""Phase functions, normalised so that isotropic scattering is 1 (the paper's eye pass).

θ is the angle between the direction the light travels and the direction towards the viewer, so
θ = 0 is forward scattering (the viewer looks into the light).
"""

from __future__ import annotations

import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.shading.model import PHASES, ModelParams


def rayleigh(cos_theta: np.ndarray | float) -> np.ndarray:
    """3/4 (1 + cos²θ): the Harris–Lastra default."""
    c = np.asarray(cos_theta, dtype=np.float64)
    return 0.75 * (1.0 + c * c)


def henyey_greenstein(cos_theta: np.ndarray | float, g: float) -> np.ndarray:
    """4π × HG(θ; g) = (1 − g²) / (1 + g² − 2g·cosθ)^(3/2); g = 0 is isotropic (1)."""
    c = np.asarray(cos_theta, dtype=np.float64)
    return (1.0 - g * g) / np.power(1.0 + g * g - 2.0 * g * c, 1.5)


def phase(cos_theta: np.ndarray | float, params: ModelParams) -> np.ndarray:
    """The phase function params.phase at cos θ (array in, float64 array out)."""
    if params.phase == "rayleigh":
        return rayleigh(cos_theta)
    if params.phase == "isotropic":
        return np.ones_like(np.asarray(cos_theta, dtype=np.float64))
    if params.phase == "henyey-greenstein":
        if not -1.0 < params.g < 1.0:
            raise CloudbakeError(f"Henyey-Greenstein g must lie in (-1, 1), got {params.g}")
        return henyey_greenstein(cos_theta, params.g)
    raise CloudbakeError(f"unknown phase function {params.phase!r}; choose one of {PHASES}")


def phase_at_zero(params: ModelParams) -> float:
    """p(0), the forward-scattering value the light pass splats with (1.5 for Rayleigh)."""
    return float(phase(1.0, params))
