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
light, so each particle visits only the 3 × 3 cells around its own. numpy on the host: O(n·m),
m the puffs a line crosses; 0.26 s for the generator's 10k cumulus on the 2-core development
machine (0.025 s at 2000), where the GL light passes of K = 3 take 0.036 s and harris's one
0.017 s: 15× harris, against issue 23's 2×. A GL pass of the same sums is the way to that.
"""

from __future__ import annotations

import numpy as np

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
    """R·σ(u·R) of a puff of peak opacity `peak` (the inverse Abel transform, docstring)."""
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


def _shares(peaks: np.ndarray, f: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The share of each pair's puff (of peak `peaks`) beyond (f, v): its own peak's table
    where the cloud has at most PEAK_LEVELS distinct peaks, else between two levels'."""
    distinct = np.unique(peaks)
    if len(distinct) <= PEAK_LEVELS:
        out = np.empty(len(f))
        for a in distinct:
            mine = peaks == a
            out[mine] = _lookup(_table(float(a)), f[mine], v[mine])
        return out
    levels = np.linspace(0.0, PEAK_CAP, PEAK_LEVELS)
    where = np.clip(peaks / PEAK_CAP * (PEAK_LEVELS - 1), 0.0, PEAK_LEVELS - 1 - 1e-9)
    low = where.astype(np.int64)
    out = np.zeros(len(f))
    for level in np.unique(low):
        mine = low == level
        w = where[mine] - level
        out[mine] = ((1.0 - w) * _lookup(_table(float(levels[level])), f[mine], v[mine])
                     + w * _lookup(_table(float(levels[level + 1])), f[mine], v[mine]))
    return out


_TABLES: dict[float, np.ndarray] = {}


def _table(peak: float) -> np.ndarray:
    if peak not in _TABLES:
        _TABLES[peak] = share_table(peak)
    return _TABLES[peak]


def _splat(f: np.ndarray) -> np.ndarray:
    """s(f) = 2f³ − 3f² + 1 for 0 ≤ f < 1 (the splat's profile)."""
    return (2.0 * f - 3.0) * f * f + 1.0


def chord_depths(cloud: Cloud, params: ModelParams, towards: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """((n,) optical depth from each centre towards the unit direction `towards` (to the
    light), (n,) along the whole line through it)."""
    n = len(cloud)
    to_light, line = np.zeros(n), np.zeros(n)
    if n == 0:
        return to_light, line
    d = np.asarray(towards, dtype=np.float64)
    d = d / np.linalg.norm(d)
    e1 = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    centres = np.asarray(cloud.positions, dtype=np.float64)
    centres = centres - centres.mean(axis=0)  # clouds may sit 1e5 m from the origin
    radii = np.asarray(cloud.radii, dtype=np.float64)
    peaks = np.clip(display_opacity(cloud, params), 0.0, PEAK_CAP)
    plane = np.stack([centres @ e1, centres @ e2], axis=1)
    size = max(float(radii.max()), 1e-30)
    cells = np.floor((plane - plane.min(axis=0)) / size).astype(np.int64) + 1
    width = int(cells[:, 1].max()) + 2
    key = cells[:, 0] * width + cells[:, 1]
    order = np.argsort(key, kind="stable")
    keys = key[order]
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            wanted = key + dx * width + dy
            lo = np.searchsorted(keys, wanted, "left")
            counts = np.searchsorted(keys, wanted, "right") - lo
            k = np.repeat(np.arange(n), counts)
            first = np.repeat(lo - np.concatenate([[0], np.cumsum(counts)[:-1]]), counts)
            j = order[first + np.arange(int(counts.sum()))]
            rel = centres[k] - centres[j]
            t = rel @ d  # the receiving centre's position along j's line, towards the light
            r2 = np.maximum(np.einsum("ij,ij->i", rel, rel) - t * t, 0.0)
            f2 = r2 / (radii[j] * radii[j])
            hit = (f2 < 1.0) & (peaks[j] > 0.0)
            k, j, t, f2 = k[hit], j[hit], t[hit], f2[hit]
            f = np.sqrt(f2)
            depth = -np.log1p(-peaks[j] * _splat(f))
            half = radii[j] * np.sqrt(1.0 - f2)
            share = _shares(peaks[j], f, t / np.maximum(half, 1e-300))
            to_light += np.bincount(k, depth * share, minlength=n)
            line += np.bincount(k, depth, minlength=n)
    return to_light, line


def octave_transmittances(cloud: Cloud, params: ModelParams, light_direction: np.ndarray,
                          octaves: int) -> tuple[np.ndarray, np.ndarray]:
    """((octaves, n) transmittance of octave i = 0 … octaves − 1, (n,) the whole line's) for a
    light travelling along `light_direction`; all 1 without attenuation."""
    n = len(cloud)
    if not params.attenuation:
        return np.ones((octaves, n)), np.ones(n)
    to_light, line = chord_depths(cloud, params, -np.asarray(light_direction, np.float64))
    forward = 0.0 if params.octave_forward is None else float(params.octave_forward)
    b = float(params.octave_extinction)
    values = np.stack([np.exp(-(1.0 - forward) * b**i * to_light) for i in range(octaves)])
    return values, np.exp(-line)
