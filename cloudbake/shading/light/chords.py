"""The octaves model's light by chords (`octave_light = "chords"`): each particle's optical depth
to the light summed over the puffs whose discs, across the light, cover its centre.

Harris's light pass composites the splats into a light buffer in the order of their centres and
reads the buffer at each centre: a puff whose centre lies a hair nearer the light shadows the
next by its whole opacity, and none shadows a puff it overlaps from behind. A puff of peak
opacity a and radius R has, along a line at impact r from its centre, the optical depth
D(r) = −ln(1 − a·s(r/R)) (the splat's own opacity profile s, so a line through it is as opaque
as the splat). Of that, the share on the light's side of a point at position t along the line
(t from the line's nearest approach to the centre, towards the light) is that of the puff's
density σ(ρ), the spherically symmetric density whose every chord has the optical depth D(r):
the inverse Abel transform of D, σ(u·R) = (6a / πR) ∫_0^√(1−u²) (1 − f) / (1 − a·s(f)) dt,
f = √(u² + t²), tabulated per peak (`share_table`, 48-node Gauss–Legendre, then the chord's
cumulative integral; a puff's core is denser than its rim, so the share is no straight line
in t). The particle's own half chord counts. Summed over every puff, this is the optical depth
from each centre out of the cloud (`to_light`) and along the whole line through it (`line`).

Octave i's transmittance is then exp(−(1 − f)·bⁱ·to_light): bⁱ its extinction scale, and f the
forward factor that the light buffer applies per splat as a colour 1 − s·(1 − f). Judged
against the path tracer's medium (reference/density.py, marched: bench/light_oracle.py):
equal within the grid's blur (tests/test_shading_chords.py); the octaves model's pattern error
on the committed references falls from 0.219 to 0.176 with every constant as shipped (README,
"Cross-validation by cloud").

Binned: the centres are put in square cells of the largest radius in the plane across the
light, so each particle visits only the 3 × 3 cells around its own (330 puffs on average for
the generator's 10k cumulus, 8 % of them hit): O(n·m), m the puffs a line crosses. The sums run
on the GL, one invocation a particle (chords.comp.glsl, `gl_chord_depths`: float32, within
1e-4 of the numpy sums, `chord_depths`, the reference; a cloud that would make one invocation
loop past llvmpipe's limit is summed on the host). On the 2-core development machine
(llvmpipe): 0.15 s at 10k particles (numpy 0.22 s), 8.5× harris's light pass, 3.3× at 2000
(`benchmarks/octaves_light_pass.py`, its "chords" row), against issue 23's 2×; a GPU runs
the invocations side by side.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from cloudbake.gl.context import check_error
from cloudbake.gl.shaders import build_compute_shader, load_shader
from cloudbake.scene import Cloud
from cloudbake.shading.colors import display_opacity
from cloudbake.shading.model import ModelParams

#: The largest peak opacity a line's optical depth takes (−ln(1 − a) ≤ 6.9), as the references'.
PEAK_CAP = 0.999
#: share_table's nodes along the impact f ∈ [0, 1] and the position v = t / h ∈ [−1, 1].
SHARE_NODES = 129
#: Peaks are tabulated at these many levels in [0, PEAK_CAP] and interpolated between (the
#: share's shape changes slowly with the peak); a cloud of few distinct peaks gets its own.
PEAK_LEVELS = 33
_GAUSS = np.polynomial.legendre.leggauss(48)


def _density(peak: float, u: np.ndarray) -> np.ndarray:
    """R·σ(u·R) of a puff of peak opacity `peak` (the inverse Abel transform, docstring).
    Written here again, not taken from reference/density.py: the references share nothing
    with the code they judge (reference/kernel.py)."""
    x, w = _GAUSS
    span = np.sqrt(np.maximum(1.0 - u * u, 0.0))
    t = 0.5 * (x + 1.0) * span[..., None]
    f = np.minimum(np.sqrt(u[..., None] ** 2 + t * t), 1.0)
    integrand = (1.0 - f) / (1.0 - peak * _splat(f))
    return 6.0 * peak / np.pi * 0.5 * span * (integrand @ w)


def share_table(peak: float, nodes: int = SHARE_NODES) -> np.ndarray:
    """(nodes, nodes): of the optical depth of a puff's chord at impact f (rows, linspace(0,
    1)), the share beyond the point v·h along it (columns, v = linspace(−1, 1), h = √(1 − f²)
    the half chord, towards the light): 1 at v = −1, 0 at v = 1."""
    fine = 8 * (nodes - 1) + 1  # the cumulative integral on a grid 8× finer, then sampled
    f = np.linspace(0.0, 1.0, nodes)[:, None]
    v = np.linspace(-1.0, 1.0, fine)[None, :]
    t = v * np.sqrt(np.maximum(1.0 - f * f, 0.0))
    sigma = _density(peak, np.minimum(np.sqrt(f * f + t * t), 1.0))
    pieces = 0.5 * (sigma[:, 1:] + sigma[:, :-1]) * np.diff(t, axis=1)
    beyond = np.concatenate([np.cumsum(pieces[:, ::-1], axis=1)[:, ::-1],
                             np.zeros((nodes, 1))], axis=1)
    total = beyond[:, :1]
    share = np.where(total > 0.0, beyond / np.where(total > 0.0, total, 1.0),
                     0.5 * (1.0 - v))  # the rim f = 1: a chord of no length
    return share[:, ::8]


def _lookup(table: np.ndarray, f: np.ndarray, v: np.ndarray) -> np.ndarray:
    """share_table bilinear at (f, v)."""
    n = table.shape[0] - 1
    x, y = np.clip(f, 0.0, 1.0) * n, (np.clip(v, -1.0, 1.0) + 1.0) * (0.5 * n)
    i, j = np.minimum(x.astype(np.int64), n - 1), np.minimum(y.astype(np.int64), n - 1)
    fx, fy = x - i, y - j
    top = table[i, j] + (table[i, j + 1] - table[i, j]) * fy
    bottom = table[i + 1, j] + (table[i + 1, j + 1] - table[i + 1, j]) * fy
    return top + (bottom - top) * fx


def _shares(levels: np.ndarray, where: np.ndarray, f: np.ndarray, v: np.ndarray
            ) -> np.ndarray:
    """The share beyond (f, v) of each pair's puff, at its place `where` among the tabulated
    peaks `levels` (_levels: a level, and a weight towards the next)."""
    low = where.astype(np.int64)
    out = np.zeros(len(f))
    for level in np.unique(low):
        mine = low == level
        out[mine] = _lookup(_table(float(levels[level])), f[mine], v[mine])
        w = where[mine] - level
        if np.any(w > 0.0):
            upper = _lookup(_table(float(levels[level + 1])), f[mine], v[mine])
            out[mine] += w * (upper - out[mine])
    return out


@lru_cache(maxsize=4 * PEAK_LEVELS)  # 130 KiB a table: a few clouds' worth, not a farm's
def _table(peak: float) -> np.ndarray:
    return share_table(peak)


def _splat(f: np.ndarray) -> np.ndarray:
    """s(f) = 2f³ − 3f² + 1 for 0 ≤ f < 1 (the splat's profile)."""
    return (2.0 * f - 3.0) * f * f + 1.0


@dataclass(frozen=True)
class _Bins:
    """A cloud's puffs binned in the plane across the light (cells of the largest radius, with
    a border of empty cells so every particle has its 3 × 3)."""

    towards: np.ndarray  #: (3,) unit, to the light
    centres: np.ndarray  #: (n, 3) from the cloud's mean
    radii: np.ndarray
    peaks: np.ndarray  #: a_k, capped at PEAK_CAP
    cells: np.ndarray  #: (n, 2) each particle's cell
    grid: tuple[int, int]  #: cells across
    order: np.ndarray  #: particles by cell (row-major: x · grid[1] + y)
    starts: np.ndarray  #: (cells + 1,) cell → first index into `order`

    def candidates(self) -> np.ndarray:
        """(n,) how many puffs each particle visits (its 3 × 3 cells' particles)."""
        counts = np.diff(self.starts)
        total = np.zeros(len(self.cells), dtype=np.int64)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                total += counts[(self.cells[:, 0] + dx) * self.grid[1] + self.cells[:, 1] + dy]
        return total


def _bins(cloud: Cloud, params: ModelParams, towards: np.ndarray) -> _Bins | None:
    """None where there is nothing to sum (no particles, or none with a radius)."""
    if len(cloud) == 0 or not np.any(np.asarray(cloud.radii) > 0.0):
        return None
    d = np.asarray(towards, dtype=np.float64)
    d = d / np.linalg.norm(d)
    e1 = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    centres = np.asarray(cloud.positions, dtype=np.float64)
    centres = centres - centres.mean(axis=0)  # clouds may sit 1e5 m from the origin
    radii = np.asarray(cloud.radii, dtype=np.float64)
    plane = np.stack([centres @ e1, centres @ e2], axis=1)
    cells = np.floor((plane - plane.min(axis=0)) / float(radii.max())).astype(np.int64) + 1
    grid = (int(cells[:, 0].max()) + 2, int(cells[:, 1].max()) + 2)
    key = cells[:, 0] * grid[1] + cells[:, 1]
    order = np.argsort(key, kind="stable")
    starts = np.searchsorted(key[order], np.arange(grid[0] * grid[1] + 1))
    return _Bins(d, centres, radii, np.clip(display_opacity(cloud, params), 0.0, PEAK_CAP),
                 cells, grid, order, starts)


def chord_depths(cloud: Cloud, params: ModelParams, towards: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """((n,) optical depth from each centre towards the unit direction `towards` (to the
    light), (n,) along the whole line through it), summed in numpy (the reference)."""
    n = len(cloud)
    to_light, line = np.zeros(n), np.zeros(n)
    bins = _bins(cloud, params, towards)
    if bins is None:
        return to_light, line  # no puff has a chord
    d, centres, radii, peaks = bins.towards, bins.centres, bins.radii, bins.peaks
    levels, where = _levels(peaks)
    key = bins.cells[:, 0] * bins.grid[1] + bins.cells[:, 1]
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            wanted = key + dx * bins.grid[1] + dy
            lo = bins.starts[wanted]
            counts = bins.starts[wanted + 1] - lo
            k = np.repeat(np.arange(n), counts)
            first = np.repeat(lo - np.concatenate([[0], np.cumsum(counts)[:-1]]), counts)
            j = bins.order[first + np.arange(int(counts.sum()))]
            rel = centres[k] - centres[j]
            t = rel @ d  # the receiving centre's position along j's line, towards the light
            r2 = np.maximum(np.einsum("ij,ij->i", rel, rel) - t * t, 0.0)
            f2 = r2 / (radii[j] * radii[j])
            hit = (f2 < 1.0) & (peaks[j] > 0.0)
            k, j, t, f2 = k[hit], j[hit], t[hit], f2[hit]
            f = np.sqrt(f2)
            depth = -np.log1p(-peaks[j] * _splat(f))
            half = radii[j] * np.sqrt(1.0 - f2)
            share = _shares(levels, where[j], f, t / np.maximum(half, 1e-300))
            to_light += np.bincount(k, depth * share, minlength=n)
            line += np.bincount(k, depth, minlength=n)
    return to_light, line


#: The most puffs one GL invocation may visit: llvmpipe quietly ends an invocation's loops after
#: 65535 iterations in all (light/exact.py, LOOP_BUDGET); a cloud that needs more is summed on
#: the host. And the most cells a bin grid may have on the GL (its starts are a buffer).
GL_MAX_CANDIDATES, GL_MAX_CELLS = 60_000, 1 << 24
_GROUP = 64  #: chords.comp.glsl's local size


def _levels(peaks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the tabulated peaks, (n,) each particle's level + weight towards the next), as _shares
    interpolates."""
    distinct = np.unique(peaks)
    if len(distinct) <= PEAK_LEVELS:
        return distinct, np.searchsorted(distinct, peaks).astype(np.float64)
    levels = np.linspace(0.0, PEAK_CAP, PEAK_LEVELS)
    return levels, np.clip(peaks / PEAK_CAP * (PEAK_LEVELS - 1), 0.0, PEAK_LEVELS - 1 - 1e-6)


def gl_chord_depths(ctx, cloud: Cloud, params: ModelParams, towards: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """chord_depths on the GL (chords.comp.glsl): the same sums in float32, one invocation a
    particle; on the host where a particle would visit more than GL_MAX_CANDIDATES puffs or
    the grid is over GL_MAX_CELLS."""
    n = len(cloud)
    bins = _bins(cloud, params, towards)
    if bins is None:
        return np.zeros(n), np.zeros(n)
    if (bins.grid[0] * bins.grid[1] > GL_MAX_CELLS
            or int(bins.candidates().max()) > GL_MAX_CANDIDATES):
        return chord_depths(cloud, params, towards)
    levels, where = _levels(bins.peaks)
    tables = np.stack([_table(float(a)) for a in levels]).astype("f4")
    program = _program(ctx)
    buffers = [ctx.buffer(np.ascontiguousarray(data, dtype=dtype).tobytes())
               for data, dtype in (
                   (np.concatenate([bins.centres, bins.radii[:, None]], axis=1), "f4"),
                   (np.stack([bins.peaks, where], axis=1), "f4"),
                   (bins.cells, "i4"), (bins.order, "u4"), (bins.starts, "u4"))]
    out = ctx.buffer(reserve=8 * n)
    shares = ctx.texture_array((SHARE_NODES, SHARE_NODES, len(levels)), 1, tables.tobytes(),
                               dtype="f4")
    try:
        for binding, buffer in enumerate([*buffers, out]):
            buffer.bind_to_storage_buffer(binding)
        shares.use(0)
        program["shares"].value = 0
        program["n_particles"].value = n
        program["grid"].value = bins.grid
        program["towards"].value = tuple(float(v) for v in bins.towards)
        program["nodes"].value = SHARE_NODES
        program.run(-(-n // _GROUP))
        depths = np.frombuffer(out.read(), dtype=np.float32).reshape(n, 2).astype(np.float64)
        check_error(ctx, "summing the chords' optical depths")
    finally:
        for buffer in (*buffers, out):
            buffer.release()
        shares.release()
    return depths[:, 0], depths[:, 1]


def _program(ctx):
    extra = ctx.extra if isinstance(ctx.extra, dict) else {}
    program = extra.get("cloudbake_chords")
    if program is None:
        program = build_compute_shader(ctx, load_shader(__file__, "chords.comp.glsl"))
        ctx.extra = {**extra, "cloudbake_chords": program}
    return program


def octave_transmittances(cloud: Cloud, params: ModelParams, light_direction: np.ndarray,
                          octaves: int, ctx=None) -> tuple[np.ndarray, np.ndarray]:
    """((octaves, n) transmittance of octave i = 0 … octaves − 1, (n,) the whole line's) for a
    light travelling along `light_direction`, summed on the GL `ctx` (else on the host); all 1
    without attenuation."""
    n = len(cloud)
    if not params.attenuation:
        return np.ones((octaves, n)), np.ones(n)
    towards = -np.asarray(light_direction, np.float64)
    to_light, line = (chord_depths(cloud, params, towards) if ctx is None else
                      gl_chord_depths(ctx, cloud, params, towards))
    return depth_transmittances(params, to_light, line, octaves)


def depth_transmittances(params: ModelParams, to_light: np.ndarray, line: np.ndarray,
                         octaves: int) -> tuple[np.ndarray, np.ndarray]:
    """octave_transmittances of given optical depths: octave i's exp(−(1 − f)·bⁱ·to_light)
    (f 0 where the model has none), and exp(−line)."""
    forward = 0.0 if params.octave_forward is None else float(params.octave_forward)
    b = float(params.octave_extinction)
    values = np.stack([np.exp(-(1.0 - forward) * b**i * to_light) for i in range(octaves)])
    return values, np.exp(-line)
