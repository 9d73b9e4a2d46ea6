"""Light-buffer geometry shared by the oracle and the GPU passes (Harris & Lastra 2001).

Everything here is float64 numpy and has no GL in it: the oracle and the GPU methods both take
their texel ranges, depths and order from these functions, so they agree on which texels each
particle reads and splats.

Texel space: texel (i, j) covers [i, i+1) × [j, j+1) and has its centre at (i+0.5, j+0.5); i runs
along the light camera's right, j along its up; world (right, up) = texel · t − R.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import frame_up, view_basis

#: The GPU quad is this much larger than the splat disc (texels) so that every texel centre with
#: r < ρ is rasterised; the fragment shader discards f ≥ 1.
QUAD_MARGIN_TEXELS = 0.5


@dataclass(frozen=True)
class LightGeometry:
    """Where each particle of a cloud falls in one light's buffer (all float64)."""

    size: int  #: L, the buffer is L × L texels
    centre: np.ndarray  #: (3,) the bounding sphere's centre C
    radius: float  #: the bounding sphere's radius R
    texel: float  #: t = 2R / L, world units per texel
    basis: np.ndarray  #: (3, 3) rows right, up, back of the light camera (back = -l)
    x: np.ndarray  #: (n,) projection of c_k in texel units along right
    y: np.ndarray  #: (n,) projection of c_k in texel units along up
    depth: np.ndarray  #: (n,) d_k = R + dot(c_k − C, l), world units, in [0, 2R]
    order: np.ndarray  #: (n,) stable argsort of depth: nearest to the light first


def light_geometry(cloud: Cloud, light: Light, params: ModelParams) -> LightGeometry:
    """Fit the light camera to the cloud's bounding sphere and project every particle."""
    size = int(params.light_buffer)
    if len(cloud) == 0:
        empty = np.zeros(0)
        return LightGeometry(size, np.zeros(3), 0.0, 0.0, np.eye(3), empty, empty, empty,
                             np.zeros(0, dtype=np.int64))
    centre, radius = cloud.bounding_sphere()
    l_dir = np.asarray(light.direction, dtype=np.float64)
    l_dir = l_dir / np.linalg.norm(l_dir)
    basis = view_basis(-l_dir, frame_up(-l_dir))
    # Subtract the centre in float64 first: clouds may sit 1e5 units from the origin.
    rel = cloud.positions - centre
    texel = 2.0 * radius / size
    scale = 1.0 / texel if texel > 0 else 0.0
    x = (rel @ basis[0] + radius) * scale
    y = (rel @ basis[1] + radius) * scale
    depth = radius + rel @ l_dir
    order = np.argsort(depth, kind="stable")
    return LightGeometry(size, centre, float(radius), texel, basis, x, y, depth, order)


def read_patches(
    x: np.ndarray, y: np.ndarray, depth: np.ndarray, texel: float, size: int, solid_angle: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Texel ranges [x0, x1) × [y0, y1) (int64) of each particle's read patch.

    The patch is a square of side max(t, sqrt(γ)·d) centred on the projection (Harris & Lastra 2001,
    "Light pass" 3): the texels whose centres lie in it, half-open, clipped to the buffer; if
    that is empty, the single texel holding the projection.
    """
    half = 0.5 * np.maximum(math.sqrt(solid_angle) * depth / texel if texel > 0 else 0.0, 1.0)
    # Centre i + 0.5 lies in [c − h, c + h) exactly when ceil(c − h − .5) ≤ i < ceil(c + h − .5).
    x0 = np.clip(np.ceil(x - half - 0.5), 0, size).astype(np.int64)
    x1 = np.clip(np.ceil(x + half - 0.5), 0, size).astype(np.int64)
    y0 = np.clip(np.ceil(y - half - 0.5), 0, size).astype(np.int64)
    y1 = np.clip(np.ceil(y + half - 0.5), 0, size).astype(np.int64)
    empty = (x1 <= x0) | (y1 <= y0)
    if np.any(empty):
        xi = np.clip(np.floor(x[empty]), 0, size - 1).astype(np.int64)
        yi = np.clip(np.floor(y[empty]), 0, size - 1).astype(np.int64)
        x0[empty], x1[empty], y0[empty], y1[empty] = xi, xi + 1, yi, yi + 1
    return x0, x1, y0, y1


def geometry_patches(geom: LightGeometry, params: ModelParams):
    """read_patches for every particle of a LightGeometry (original particle order)."""
    return read_patches(geom.x, geom.y, geom.depth, geom.texel, geom.size, params.solid_angle)


def particle_opacity(cloud: Cloud, params: ModelParams) -> np.ndarray:
    """w_k = opacity_k · (1 − e^(−τ·density_k)) / (1 − e^(−τ)): the splat's opacity scale."""
    tau = params.extinction
    if tau <= 0:
        return cloud.opacity.copy()
    return cloud.opacity * (-np.expm1(-tau * cloud.density)) / (-math.expm1(-tau))


def splat_footprint(
    radii: np.ndarray, texel: float, weight: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(ρ_k in texels, the splat's opacity scale) in the light buffer.

    Decision: a particle smaller than a texel is splatted with ρ = one texel (so its disc holds at
    least one texel centre) and its weight scaled by (R_k/ρ_k)², which keeps the splat's
    integrated opacity ∝ w_k·R_k², so sub-texel particles still cast their share of shadow.
    """
    if texel <= 0:
        return np.ones_like(radii), np.zeros_like(weight)
    rho = np.maximum(radii / texel, 1.0)
    return rho, weight * np.square(radii / texel / rho)


def splat_boxes(
    x: np.ndarray, y: np.ndarray, rho: np.ndarray, size: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Texel ranges [i0, i1) × [j0, j1) (int64) holding every texel centre within ρ of (x, y).

    Conservative by up to one texel per side; the f < 1 test picks the splatted texels.
    """
    i0 = np.clip(np.floor(x - rho - 0.5), 0, size).astype(np.int64)
    i1 = np.clip(np.ceil(x + rho - 0.5), 0, size).astype(np.int64)
    j0 = np.clip(np.floor(y - rho - 0.5), 0, size).astype(np.int64)
    j1 = np.clip(np.ceil(y + rho - 0.5), 0, size).astype(np.int64)
    return i0, np.maximum(i1, i0), j0, np.maximum(j1, j0)


def splat_kernel(f: np.ndarray) -> np.ndarray:
    """2f³ − 3f² + 1 for f < 1, else 0 (Harris & Lastra 2001, the particle splat; without v0)."""
    return np.where(f < 1.0, (2.0 * f - 3.0) * f * f + 1.0, 0.0)


#: The most light a particle may pass on forward: the splat colour factor is capped here.
MAX_FORWARD_FACTOR = 1.0


def splat_colors_factor(cloud: Cloud, params: ModelParams, phase_zero: float) -> np.ndarray:
    """min(p(0)·scatter_k, 1) with scatter_k = albedo_k·τ·γ/(4π): the splat colour is this × I_k.

    Decision (stability): with Rayleigh p(0)·scatter = 0.77, but a forward-peaked phase (HG
    g = 0.6 has p(0) = 10) makes the factor > 1, and the recurrence I ← c·s + (1 − s)·I then
    grows without bound along the light path (seen: I ≈ 1e5 through a 1200-particle cumulus).
    A particle cannot pass on more light than reaches it, so the factor is capped at 1.
    """
    factor = phase_zero * cloud.albedo * params.extinction * params.solid_angle / (4.0 * math.pi)
    return np.minimum(factor, MAX_FORWARD_FACTOR)
