"""Per-particle light-buffer data in light order, as the GPU methods upload it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.light.buffer import (
    geometry_patches,
    light_geometry,
    particle_opacity,
    splat_boxes,
    splat_colors_factor,
    splat_footprint,
)
from cloudbake.shading.model import ModelParams
from cloudbake.shading.phase import phase_at_zero


@dataclass(frozen=True)
class SortedParticles:
    """What the GPU methods upload: per particle, in light order (nearest to the light first)."""

    size: int  #: L
    order: np.ndarray  #: (n,) original index of the k-th particle in light order
    patches: np.ndarray  #: (n, 4) int32 read patch x0, x1, y0, y1
    splats: np.ndarray  #: (n, 4) float32 splat x, y (texels), ρ (texels), opacity w_k·v0
    boxes: np.ndarray  #: (n, 4) int32 splat texel box i0, i1, j0, j1
    colour_factor: np.ndarray  #: (n,) float32 p(0)·scatter_k (the splat colour is this × I_k)
    #: e: the splats' opacity is 1 − (1 − s)^e (octave i of --model octaves: e = bⁱ; 1: s)
    opacity_exponent: float = 1.0

    def __len__(self) -> int:
        return int(self.order.shape[0])


def sorted_particles(cloud: Cloud, light: Light, params: ModelParams) -> SortedParticles:
    """The light-buffer geometry of every particle, in light order, ready for upload."""
    geom = light_geometry(cloud, light, params)
    order = geom.order
    x0, x1, y0, y1 = geometry_patches(geom, params)
    rho, weight = splat_footprint(cloud.radii, geom.texel, particle_opacity(cloud, params))
    i0, i1, j0, j1 = splat_boxes(geom.x, geom.y, rho, geom.size)
    opacity = weight * params.splat_peak
    colour = splat_colors_factor(cloud, params, phase_at_zero(params))
    # Cast while stacking, then np.take rows: several times faster than fancy-indexing rows.
    return SortedParticles(
        size=geom.size,
        order=order,
        patches=_rows_in_order([x0, x1, y0, y1], order, np.int32),
        splats=_rows_in_order([geom.x, geom.y, rho, opacity], order, np.float32),
        boxes=_rows_in_order([i0, i1, j0, j1], order, np.int32),
        colour_factor=colour[order].astype(np.float32),
    )


def _rows_in_order(columns: list[np.ndarray], order: np.ndarray, dtype) -> np.ndarray:
    return np.take(np.stack(columns, axis=1, dtype=dtype), order, axis=0)


def unsort(values_in_light_order: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Values given in light order, returned in the cloud's original order (float64)."""
    out = np.empty(order.shape[0])
    out[order] = values_in_light_order
    return out
