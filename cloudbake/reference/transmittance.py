"""The alpha oracle: transmittance through the particle kernels, per pixel (numpy only).

The view is cloudbake's orthographic frame camera (cloudbake.views.camera): `direction` is the
unit vector cloud → viewer, the image covers the bounding sphere's [−R, R]² in (right, up) of
`view_basis(direction, up)`, row 0 at the top, one ray per pixel centre (or per sub-pixel
sample). Along an orthographic ray a particle's impact distance is its distance from the ray in
the image plane, so per pixel

    alpha = 1 − Π_k (1 − α_k(r_k))      (Harris & Lastra 2001, the eye pass: alpha is 1 − Π(1 − s)).

`optical_depth_image` instead ray-marches a DensityGrid, so a test can show that the voxelised
field reproduces that alpha as 1 − e^(−depth).
"""

from __future__ import annotations

import math

import numpy as np

from cloudbake.reference.density import DensityGrid
from cloudbake.reference.kernel import peak_opacity, splat_profile
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import view_basis

#: Ray-march step as a fraction of a voxel (midpoint rule on the trilinear field).
MARCH_STEP_VOXELS = 0.25
#: Samples evaluated at once by the ray marcher (bounds its memory to ~100 MB).
_MARCH_CHUNK = 1 << 21


def sample_offsets(size: int, radius: float, samples_per_axis: int = 1) -> np.ndarray:
    """(size·s,) image-plane coordinates of the sample columns, left to right (s per pixel)."""
    n = size * samples_per_axis
    return -radius + (np.arange(n) + 0.5) * (2.0 * radius / n)


def alpha_image(
    cloud: Cloud, params: ModelParams, direction: np.ndarray, up: np.ndarray, size: int
) -> np.ndarray:
    """(size, size) float64 alpha of the splats at each pixel centre, row 0 at the top."""
    return _composite(cloud, params, direction, up, size, depth=False)[0]


def alpha_and_depth_image(
    cloud: Cloud, params: ModelParams, direction: np.ndarray, up: np.ndarray, size: int
) -> tuple[np.ndarray, np.ndarray]:
    """(alpha, Σ depth·weight), each (size, size) float64: the weight of splat k at a pixel
    is what it adds to the alpha there, s_k · Π_(j in front of k)(1 − s_j), and its depth
    its centre's along `direction` in bounding radii (spec/impostors.md, "Depth and parallax
    blending"); the depth map is the sum over alpha where alpha > 0."""
    return _composite(cloud, params, direction, up, size, depth=True)[:2]


def alpha_depth_and_squares_image(
    cloud: Cloud, params: ModelParams, direction: np.ndarray, up: np.ndarray, size: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """alpha_and_depth_image and Σ depth²·weight beside it (float64): the spread map
    (--maps spread) is √(Σ depth²·weight / alpha − depth map²) where alpha > 0."""
    return _composite(cloud, params, direction, up, size, depth=True)


def _composite(cloud: Cloud, params: ModelParams, direction: np.ndarray, up: np.ndarray,
               size: int, *, depth: bool
               ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    centre, radius = cloud.bounding_sphere()
    basis = view_basis(direction, up)
    projected = (cloud.positions - centre) @ basis[:2].T  # float64, centre subtracted first
    columns = sample_offsets(size, radius)
    rows = -columns  # image y runs downwards
    pixel = 2.0 * radius / size
    transmittance = np.ones((size, size))
    peaks = peak_opacity(cloud, params)
    along = (cloud.positions - centre) @ basis[2] / radius
    weighted = np.zeros((size, size)) if depth else None
    squares = np.zeros((size, size)) if depth else None
    # Front to back: the eye pass's back-to-front order (stable) reversed, so that
    # `transmittance` is what lies in front of k.
    order = np.flatnonzero(peaks > 0.0)
    if depth:
        order = order[np.argsort(along[order], kind="stable")][::-1]
    for k in order:
        (x, y), r_k = projected[k], float(cloud.radii[k])
        # Pixel index windows holding every centre within r_k of the particle.
        j0, j1 = _window(x - r_k, x + r_k, radius, pixel, size)
        i0, i1 = _window(-(y + r_k), -(y - r_k), radius, pixel, size)
        if j1 < j0 or i1 < i0:
            continue
        dx = columns[j0:j1 + 1] - x
        dy = rows[i0:i1 + 1] - y
        f = np.sqrt(dy[:, None] ** 2 + dx[None, :] ** 2) / r_k
        s_k = peaks[k] * splat_profile(f)
        window = (slice(i0, i1 + 1), slice(j0, j1 + 1))
        if depth:
            weight = s_k * transmittance[window]
            weighted[window] += along[k] * weight
            squares[window] += along[k] ** 2 * weight
        transmittance[window] *= 1.0 - s_k
    return 1.0 - transmittance, weighted, squares


def _window(a: float, b: float, radius: float, pixel: float, size: int) -> tuple[int, int]:
    """First and last pixel index whose centre lies in [a, b] (coordinates from −radius)."""
    first = max(math.ceil((a + radius) / pixel - 0.5), 0)
    last = min(math.floor((b + radius) / pixel - 0.5), size - 1)
    return first, last


def optical_depth_image(
    grid: DensityGrid,
    direction: np.ndarray,
    up: np.ndarray,
    size: int,
    *,
    samples_per_axis: int = 1,
) -> np.ndarray:
    """(size, size) float64 optical depth of the grid along each pixel's ray (row 0 at top).

    With samples_per_axis = s > 1, s×s rays per pixel are averaged in transmittance: the result
    is −ln(mean e^(−depth)), so 1 − e^(−result) is the pixel's box-filtered alpha.
    """
    basis = view_basis(direction, up)
    radius = grid.radius
    offsets = sample_offsets(size, radius, samples_per_axis)
    step = MARCH_STEP_VOXELS * grid.voxel_size
    n_steps = max(math.ceil(2.0 * radius / step), 1)
    step = 2.0 * radius / n_steps
    # Depth along the ray from the sphere's viewer-facing side, at the midpoints of the steps.
    depths = radius - (np.arange(n_steps) + 0.5) * step
    base = grid.centre - grid.lo  # float64: the grid frame, relative to its own corner
    n = offsets.size
    out = np.zeros((n, n))
    rows_per_chunk = max(_MARCH_CHUNK // (n * n_steps), 1)
    for r0 in range(0, n, rows_per_chunk):
        ys = -offsets[r0:r0 + rows_per_chunk]  # image y runs downwards
        points = (base
                  + ys[:, None, None, None] * basis[1]
                  + offsets[None, :, None, None] * basis[0]
                  + depths[None, None, :, None] * basis[2])
        out[r0:r0 + ys.size] = trilinear(grid, points).sum(axis=-1) * step
    if samples_per_axis > 1:
        s = samples_per_axis
        mean_t = np.exp(-out).reshape(size, s, size, s).mean(axis=(1, 3))
        return -np.log(mean_t)
    return out


def optical_depth_along(grid: DensityGrid, points: np.ndarray, direction: np.ndarray
                        ) -> np.ndarray:
    """(m,) ∫ σ_t from each of (m, 3) baked-space `points` along the unit `direction` out of
    the grid, marched as optical_depth_image marches (MARCH_STEP_VOXELS, the midpoint rule on
    the trilinear field): what the medium the path tracer renders does to light between the
    points and the cloud's edge that way."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    step = MARCH_STEP_VOXELS * grid.voxel_size
    start = np.asarray(points, dtype=np.float64) - grid.lo  # the grid frame, as trilinear's
    depth = np.zeros(len(start))
    for s in range(math.ceil(np.linalg.norm(grid.hi - grid.lo) / step) + 1):
        depth += step * trilinear(grid, start + ((s + 0.5) * step) * d)
    return depth


def trilinear(grid: DensityGrid, points: np.ndarray) -> np.ndarray:
    """σ_t at `points` (..., 3), metres from grid.lo: cell-centred, zero outside the box."""
    nx, ny, nz = grid.shape_xyz
    limits = np.array([nx, ny, nz])
    g = points / grid.voxel_size - 0.5
    inside = np.all((points >= 0.0) & (g <= limits - 0.5), axis=-1)
    base = np.floor(g)
    frac = g - base
    i0 = np.clip(base.astype(np.int64), 0, limits - 1)  # clamped reads, as gridvolume's
    i1 = np.clip(i0 + 1, 0, limits - 1)
    data = grid.sigma_t
    result = np.zeros(points.shape[:-1])
    for cz in (0, 1):
        iz, wz = (i0, 1.0 - frac) if cz == 0 else (i1, frac)
        for cy in (0, 1):
            iy, wy = (i0, 1.0 - frac) if cy == 0 else (i1, frac)
            for cx in (0, 1):
                ix, wx = (i0, 1.0 - frac) if cx == 0 else (i1, frac)
                weight = wz[..., 2] * wy[..., 1] * wx[..., 0]
                result += weight * data[iz[..., 2], iy[..., 1], ix[..., 0]]
    return np.where(inside, result, 0.0)
