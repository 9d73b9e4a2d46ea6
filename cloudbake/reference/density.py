"""The cloud's particle kernels voxelised into an extinction grid (numpy only).

Derivation (exact inverse Abel transform, then point sampling)
-------------------------------------------------------------
A Harris splat is a camera-facing billboard, so the same opacity profile is seen from every
direction (Harris & Lastra 2001, the particle splat). A spherically symmetric density σ_k(ρ), ρ the
distance from the particle's centre, projects the same way from every direction too. Along a
ray at impact distance r its optical depth is the Abel transform

    D(r) = 2 ∫_r^R σ(ρ) ρ dρ / √(ρ² − r²),

and we require D(r) = −ln(1 − α(r)), α(r) = a·s(r/R), s(f) = 2f³ − 3f² + 1, a = v0·w
(kernel.py), so that 1 − e^(−D) is the splat's opacity exactly. The inverse Abel transform

    σ(ρ) = −(1/π) ∫_ρ^R D'(r) dr / √(r² − ρ²),   D'(r) = −6a·f(1 − f) / (R·(1 − a·s(f))),

with f = r/R, u = ρ/R and the substitution t = √(f² − u²) (which removes the 1/√ singularity)
becomes

    σ(ρ) = (6a / (π R)) ∫_0^√(1−u²) (1 − f) / (1 − a·s(f)) dt,   f = √(u² + t²).

The integrand is smooth, so 48-node Gauss–Legendre quadrature evaluates it; σ is tabulated once
per distinct a on 1025 nodes in u and interpolated linearly (integrating the table forward along
chords gives back −ln(1 − α) to 2e-4 relative, in the tests). σ is finite at the centre,
σ(0) ≈ 3a/(πR) for small a, and falls as (1 − u)^1.5 at the rim. For a → 0 the
integral has the closed form σ ≈ (6a/(πR))·(T/2 − (u²/2)·ln((1 + T)/u)), T = √(1 − u²), which
the tests use as an independent check.

Overlapping particles add their σ, so optical depths add and transmittances multiply: the
volume reproduces alpha = 1 − Π_k (1 − α_k(r_k)) of the splats for any arrangement. The only
approximation is the grid: σ is point-sampled at voxel centres and read back by trilinear
interpolation (as Mitsuba's gridvolume does), which blurs each kernel by a one-voxel tent.
That costs accuracy in proportion to (voxel / radius)²: the ray-marched alpha of a particle
whose radius spans 8 voxels is within 0.006 of the splat's (v0 = 0.4; 0.017 at peak 0.999), at 4
voxels within 0.025 (0.07), measured in tests/test_reference_density.py against the bound
VOXEL_ALPHA_COEFF·(voxel / R_min)². Particles narrower than a voxel are aliased: use
`resolution_for`, which gives the smallest particle 8 voxels of radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cloudbake.reference.kernel import peak_opacity, splat_profile
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams

#: Nodes of the radial table σ̂(u), u = ρ/R in [0, 1].
_TABLE_NODES = 1025
#: Gauss–Legendre nodes of the inverse-Abel integral.
_GAUSS_NODES = 48
#: |alpha of the grid − alpha of the splats| ≤ VOXEL_ALPHA_COEFF · (voxel / smallest radius)²:
#: the trilinear tent's O(h²) blur, whose coefficient measures ≤ 1.1 for peaks 0.4–0.999; 2×
#: margin for placements and directions not measured.
VOXEL_ALPHA_COEFF = 2.0
#: Empty voxels around the particles' box, so the grid is zero at its faces (clamped reads).
_PAD_VOXELS = 1


@dataclass(frozen=True)
class DensityGrid:
    """Extinction σ_t (1/m) at voxel centres of an axis-aligned box in baked space."""

    sigma_t: np.ndarray  #: (nz, ny, nx) float32, indexed [z, y, x] (Mitsuba's VolumeGrid order)
    lo: np.ndarray  #: (3,) float64 baked-space corner of the box (voxel faces), x, y, z
    voxel_size: float  #: metres; voxels are cubes
    centre: np.ndarray  #: (3,) float64 bounding-sphere centre of the cloud (the image framing)
    radius: float  #: bounding-sphere radius of the cloud

    @property
    def shape_xyz(self) -> tuple[int, int, int]:
        nz, ny, nx = self.sigma_t.shape
        return nx, ny, nz

    @property
    def hi(self) -> np.ndarray:
        """(3,) float64 the opposite corner of the box."""
        return self.lo + self.voxel_size * np.array(self.shape_xyz, dtype=np.float64)


def radial_extinction_table(peak: float, nodes: int = _TABLE_NODES) -> np.ndarray:
    """R·σ(u·R) on u = linspace(0, 1, nodes) for a kernel of peak opacity `peak` (docstring)."""
    u = np.linspace(0.0, 1.0, nodes)
    x, w = np.polynomial.legendre.leggauss(_GAUSS_NODES)
    span = np.sqrt(np.maximum(1.0 - u * u, 0.0))  # T(u): the t-range of the integral
    t = 0.5 * (x[None, :] + 1.0) * span[:, None]
    f = np.minimum(np.sqrt(u[:, None] ** 2 + t * t), 1.0)
    integrand = (1.0 - f) / (1.0 - peak * splat_profile(f))
    integral = 0.5 * span * (integrand @ w)
    return 6.0 * peak / math.pi * integral


def voxelize(cloud: Cloud, params: ModelParams, resolution: int) -> DensityGrid:
    """σ_t of the cloud on a grid with `resolution` voxels along the particles' longest side."""
    if resolution < 1:
        raise ValueError(f"resolution must be at least 1, got {resolution}")
    if len(cloud) == 0:
        raise ValueError("cannot voxelise a cloud with no particles")
    centre, radius = cloud.bounding_sphere()
    box_lo = (cloud.positions - cloud.radii[:, None]).min(axis=0)
    box_hi = (cloud.positions + cloud.radii[:, None]).max(axis=0)
    extent = box_hi - box_lo
    h = float(extent.max()) / resolution
    core = np.maximum(np.ceil(extent / h - 1e-9).astype(int), 1)
    counts = core + 2 * _PAD_VOXELS
    # Centre the voxel block on the box; all offsets are float64 relative to the box.
    lo = box_lo - 0.5 * (core * h - extent) - _PAD_VOXELS * h

    sigma = np.zeros(counts[::-1], dtype=np.float64)  # [z, y, x]
    peaks = peak_opacity(cloud, params)
    tables = {a: radial_extinction_table(a) for a in np.unique(peaks) if a > 0.0}
    u_nodes = np.linspace(0.0, 1.0, _TABLE_NODES)
    for k in np.flatnonzero(peaks > 0.0):
        rel = cloud.positions[k] - lo  # float64: clouds may sit 1e5 m from the origin
        r_k = float(cloud.radii[k])
        first = np.maximum(np.ceil((rel - r_k) / h - 0.5).astype(int), 0)
        last = np.minimum(np.floor((rel + r_k) / h - 0.5).astype(int), counts - 1)
        if np.any(last < first):
            continue  # the ball holds no voxel centre
        axes = [(np.arange(first[i], last[i] + 1) + 0.5) * h - rel[i] for i in range(3)]
        dist2 = axes[2][:, None, None] ** 2 + axes[1][None, :, None] ** 2 + axes[0] ** 2
        u = np.sqrt(dist2) / r_k
        values = np.interp(u, u_nodes, tables[peaks[k]], right=0.0) / r_k
        block = (slice(first[2], last[2] + 1), slice(first[1], last[1] + 1),
                 slice(first[0], last[0] + 1))
        sigma[block] += values
    return DensityGrid(sigma_t=sigma.astype(np.float32), lo=lo, voxel_size=h,
                       centre=centre, radius=radius)


def resolution_for(cloud: Cloud, voxels_per_radius: float = 8.0, cap: int = 192) -> int:
    """A resolution giving the smallest particle `voxels_per_radius` voxels of radius (≤ cap)."""
    box = (cloud.positions + cloud.radii[:, None]).max(axis=0) - \
        (cloud.positions - cloud.radii[:, None]).min(axis=0)
    smallest = float(cloud.radii[cloud.radii > 0].min()) if np.any(cloud.radii > 0) else 1.0
    return int(min(max(math.ceil(voxels_per_radius * float(box.max()) / smallest), 1), cap))
