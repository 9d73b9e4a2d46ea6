"""Procedural cloud particle sets (numpy only; generate_stage writes them): `cloudbake generate`.

Everything is in baked space (Y up, metres) and drawn from np.random.default_rng(seed), so
the same kind, seed and count give identical arrays. Puff radii come from the volume each
particle must fill: N balls of mean radius r hold OVERLAP times the cloud's volume.
"""

from __future__ import annotations

import math

import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.scene import Cloud, Light

KINDS = ("cumulus", "stratus", "field")
DESCRIPTIONS = {
    "cumulus": "one flat-bottomed heaped cloud of overlapping puffs, about 1 km across",
    "stratus": "a wide thin layer, about 3 km by 2 km and 200 m thick",
    "field": "several small cumulus clouds spread over about 5 km, one Points prim each",
}
DEFAULT_PARTICLES = 2000

#: Cloud base altitude (m): fair-weather cumulus bases sit around 1 km.
CUMULUS_BASE = 1000.0
STRATUS_BASE = 600.0
#: Sum of the puff volumes / the cloud's volume: puffs overlap so the cloud has no holes.
OVERLAP = 3.0
#: The sun: 35° above the horizon in the north-west (SUN_AZIMUTH_DEG turns from +Z towards +X;
#: on the compass of `view --sun`, 0 = north = −Z and 90 = east = +X, that is 315°), its light
#: travelling south-east; slightly warm white.
SUN_ELEVATION_DEG = 35.0
SUN_AZIMUTH_DEG = 225.0
SUN_COLOR = (1.0, 0.97, 0.92)


def sun() -> Light:
    """The generated stages' one DistantLight (fixed, whatever the seed)."""
    elevation, azimuth = math.radians(SUN_ELEVATION_DEG), math.radians(SUN_AZIMUTH_DEG)
    towards_sun = np.array(
        [
            math.cos(elevation) * math.sin(azimuth),
            math.sin(elevation),
            math.cos(elevation) * math.cos(azimuth),
        ]
    )
    return Light(name="sun", path="/World/sun", direction=-towards_sun, color=np.array(SUN_COLOR))


def _mean_radius(volume: float, count: int) -> float:
    """r with count · (4/3)πr³ = OVERLAP · volume."""
    return (OVERLAP * volume / (count * 4.0 / 3.0 * math.pi)) ** (1.0 / 3.0)


def _domes(rng: np.random.Generator, scale: float) -> np.ndarray:
    """Half-ellipsoids (cx, cz, half-width, height) whose union is a heaped cloud."""
    count = int(rng.integers(4, 8))
    angle = rng.uniform(0.0, 2.0 * math.pi, count)
    # The first dome is the central tower; the others lean on it from the sides.
    offset = scale * rng.uniform(0.0, 0.25, count) * np.r_[0.0, np.ones(count - 1)]
    half_width = scale * rng.uniform(0.22, 0.32, count)
    height = half_width * rng.uniform(0.9, 1.6, count) * np.r_[1.3, np.ones(count - 1)]
    return np.stack([offset * np.cos(angle), offset * np.sin(angle), half_width, height], axis=1)


def _inside_depth(points: np.ndarray, domes: np.ndarray, base: float) -> np.ndarray:
    """1 − (normalised ellipsoid distance to the nearest dome): > 0 inside the cloud."""
    dx = points[:, None, 0] - domes[None, :, 0]
    dz = points[:, None, 2] - domes[None, :, 1]
    dy = points[:, None, 1] - base
    q = np.sqrt((dx**2 + dz**2) / domes[None, :, 2] ** 2 + dy**2 / domes[None, :, 3] ** 2)
    return 1.0 - q.min(axis=1)


def cumulus_arrays(
    rng: np.random.Generator, particles: int, scale: float = 1000.0, centre=(0.0, 0.0)
) -> tuple[np.ndarray, np.ndarray]:
    """Positions (n, 3) and radii (n,) of one cumulus about `scale` metres across."""
    domes = _domes(rng, scale)
    reach = np.abs(domes[:, :2]).max() + domes[:, 2].max()
    low = np.array([-reach, CUMULUS_BASE, -reach])
    high = np.array([reach, CUMULUS_BASE + domes[:, 3].max(), reach])
    accepted, drawn = [], 0
    while sum(len(a) for a in accepted) < particles:
        # Rejection sampling of the domes' union, in batches: deterministic for a given rng.
        batch = rng.uniform(low, high, size=(max(4 * particles, 256), 3))
        drawn += len(batch)
        accepted.append(batch[_inside_depth(batch, domes, CUMULUS_BASE) > 0.0])
    points = np.concatenate(accepted)[:particles]
    kept = sum(len(a) for a in accepted)
    volume = float(np.prod(high - low)) * kept / drawn
    depth = _inside_depth(points, domes, CUMULUS_BASE)
    # Bigger puffs inside, smaller ones at the edges (0.5 to 1.5 × the mean radius).
    radii = _mean_radius(volume, particles) * (0.5 + depth) * rng.uniform(0.85, 1.15, particles)
    # A flat base: no puff reaches below the cloud base.
    points[:, 1] = np.maximum(points[:, 1], CUMULUS_BASE + radii)
    points[:, [0, 2]] += np.asarray(centre, dtype=np.float64)
    return points, radii


def stratus_arrays(rng: np.random.Generator, particles: int) -> tuple[np.ndarray, np.ndarray]:
    """A layer about 3 km × 2 km, 200 m thick, its top gently undulating."""
    half = np.array([1500.0, 1000.0])
    thickness = 200.0
    # Points in the ellipse x²/a² + z²/b² ≤ 1, uniform over its area.
    radius = np.sqrt(rng.uniform(0.0, 1.0, particles))
    angle = rng.uniform(0.0, 2.0 * math.pi, particles)
    x, z = half[0] * radius * np.cos(angle), half[1] * radius * np.sin(angle)
    waves = rng.uniform(-1.0, 1.0, (4, 3))  # (kx, kz, phase) per wave
    top = 0.75 + 0.25 * np.mean(
        [np.sin(w[0] * x / 300.0 + w[1] * z / 300.0 + math.pi * w[2]) for w in waves], axis=0
    )
    # Thinner towards the rim so the layer fades out instead of ending in a wall.
    local_thickness = thickness * top * np.sqrt(1.0 - radius**2 + 0.05)
    height = rng.uniform(0.0, 1.0, particles)
    y = STRATUS_BASE + local_thickness * height
    volume = math.pi * half[0] * half[1] * thickness * 0.6
    middle = 1.0 - np.abs(2.0 * height - 1.0)
    radii = (
        _mean_radius(volume, particles)
        * np.minimum(1.0, 0.6 + 0.4 * middle)
        * np.sqrt(1.0 - 0.7 * radius**2)
        * rng.uniform(0.85, 1.15, particles)
    )
    return np.stack([x, y, z], axis=1), radii


def _split(total: int, weights: np.ndarray) -> np.ndarray:
    """`total` as len(weights) counts ≥ 1 in proportion to weights (largest remainders)."""
    spare = total - len(weights)
    exact = spare * weights / weights.sum()
    counts = np.floor(exact).astype(int)
    order = np.argsort(-(exact - counts), kind="stable")
    counts[order[: spare - counts.sum()]] += 1
    return counts + 1


def _field(rng: np.random.Generator, particles: int) -> list[Cloud]:
    """5–8 small cumulus at least their sizes apart, the particles split by volume."""
    count = min(int(rng.integers(5, 9)), particles)
    scales = rng.uniform(300.0, 600.0, count)
    centres: list[np.ndarray] = []
    while len(centres) < count:
        candidate = rng.uniform(-2500.0, 2500.0, 2)
        size = scales[len(centres)]
        placed = zip(centres, scales[: len(centres)], strict=True)
        if all(np.linalg.norm(candidate - c) > 0.6 * (size + s) for c, s in placed):
            centres.append(candidate)
    counts = _split(particles, scales**3)
    clouds = []
    for i in range(count):
        positions, radii = cumulus_arrays(rng, int(counts[i]), scales[i], centres[i])
        name = f"cumulus_{i + 1:02d}"
        clouds.append(Cloud.from_arrays(name, positions, radii, path=f"/World/{name}"))
    return clouds


def generate(kind: str, seed: int, particles: int) -> tuple[list[Cloud], list[Light]]:
    """Clouds of `kind` (one of KINDS) with `particles` particles in all, and one sun."""
    if kind not in KINDS:
        raise CloudbakeError(f"unknown cloud kind {kind!r}: choose one of {', '.join(KINDS)}")
    if particles < 1:
        raise CloudbakeError(f"particles must be at least 1 (got {particles})")
    rng = np.random.default_rng(seed)
    if kind == "field":
        return _field(rng, particles), [sun()]
    arrays = cumulus_arrays if kind == "cumulus" else stratus_arrays
    positions, radii = arrays(rng, particles)
    return [Cloud.from_arrays(kind, positions, radii, path=f"/World/{kind}")], [sun()]


#: Extra lights for `generate --lights N` beyond the generator's sun: (direction it travels,
#: colour) — a warm low evening sun from the west, then a cool sky fill from the north.
EXTRA_LIGHTS = (
    ((0.93, -0.30, 0.20), (1.0, 0.62, 0.35)),
    ((0.10, -0.60, 0.79), (0.35, 0.45, 0.65)),
)


def generate_stage(kind: str, out: str, *, seed: int = 0, particles: int = 2000,
                   lights: int = 1, up_axis: str = "Y", meters_per_unit: float = 1.0,
                   overwrite: bool = False, show_progress: bool = False) -> dict:
    """A procedural cloud stage (generate) written as UsdGeom.Points."""
    # USD and files only when a stage is written.
    from cloudbake.output import check_output_file, staged_file
    from cloudbake.progress import ProgressBar
    from cloudbake.usd.write import check_layer_path, write_points_stage

    check_layer_path(out)
    check_output_file(out, overwrite=overwrite)
    bar = ProgressBar(2, "generating", show_progress)  # millions of particles take seconds
    clouds, base = generate(kind, seed, particles)
    bar(1)
    chosen = list(base[:lights])
    for i in range(max(0, lights - len(chosen))):
        direction, colour = EXTRA_LIGHTS[i % len(EXTRA_LIGHTS)]
        d = np.asarray(direction) / np.linalg.norm(direction)
        chosen.append(Light(name=f"light_{i + 2}", path=f"/World/light_{i + 2}",
                            direction=d, color=np.asarray(colour, dtype=np.float64)))
    with staged_file(out, overwrite=overwrite) as staging:
        write_points_stage(staging, clouds, chosen, up_axis, meters_per_unit)
    bar(1)
    bar.close()
    return {"output": str(out), "kind": kind, "seed": seed, "clouds": len(clouds),
            "particles": int(sum(len(c) for c in clouds)), "lights": len(chosen)}
