"""The particle clouds of the wide reference set (reference/wide.py): builders by character.

Every builder draws from np.random.default_rng(seed) alone, so a cloud is a function of its
arguments. Scales are real (metres, baked space, Y up): 100 m to 2 km, 300 to 5000 particles.

- heaps and towers: dense overlapping puffs (opacity near 1 through the middle);
- wisps and sheets: thin, faint streaks and layers (low displayOpacity);
- layered stratocumulus: one or two cellular layers with holes between the cells;
- "volume-tool" clouds: particles placed where a smooth noise field, fading towards an
  ellipsoid's edge, is dense; big puffs inside, small ones at the fringe (how Houdini- or
  Blender-style cloud tools scatter points into a noise density before splatting).
"""

from __future__ import annotations

import math

import numpy as np

from cloudbake.generate import generate
from cloudbake.scene import Cloud


def generated(name: str, kind: str, seed: int, particles: int, scale: float = 1.0) -> Cloud:
    """The generator's cloud of `kind` (for a field: its member with the most particles),
    scaled by `scale` about its centre."""
    clouds = generate(kind, seed, particles)[0]
    cloud = max(clouds, key=len)
    centre = cloud.positions.mean(axis=0)
    positions = centre + (cloud.positions - centre) * scale
    return Cloud.from_arrays(name, positions, cloud.radii * scale, path=f"/World/{name}")


def heap(name: str, seed: int, particles: int, half: tuple[float, float, float],
         radius: tuple[float, float]) -> Cloud:
    """A flat-bottomed half-ellipsoid of `half` axes (m) filled with overlapping puffs whose
    radii lie in `radius`, smaller towards the rim."""
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=(particles, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    reach = rng.uniform(0.0, 1.0, particles) ** (1.0 / 3.0)
    offsets = direction * reach[:, None] * np.asarray(half)
    offsets[:, 1] = np.abs(offsets[:, 1])
    radii = rng.uniform(*radius, particles) * (1.0 - 0.4 * reach)
    return Cloud.from_arrays(name, offsets + np.array([0.0, 1200.0, 0.0]), radii,
                             path=f"/World/{name}")


def tower(name: str, seed: int, particles: int, width: float, height: float,
          radius: tuple[float, float]) -> Cloud:
    """A dense column `width` wide and `height` tall, narrowing by 30 % towards its top."""
    rng = np.random.default_rng(seed)
    up = rng.uniform(0.0, 1.0, particles)
    angle = rng.uniform(0.0, 2.0 * math.pi, particles)
    reach = np.sqrt(rng.uniform(0.0, 1.0, particles)) * 0.5 * width * (1.0 - 0.3 * up)
    positions = np.stack([reach * np.cos(angle), 1000.0 + height * up, reach * np.sin(angle)],
                         axis=1)
    return Cloud.from_arrays(name, positions, rng.uniform(*radius, particles),
                             path=f"/World/{name}")


def wisp(name: str, seed: int, particles: int, length: float, opacity: float) -> Cloud:
    """A thin curved streak `length` long, hooked at one end, faint (displayOpacity)."""
    rng = np.random.default_rng(seed)
    t = rng.uniform(-1.0, 1.0, particles)
    y = 2500.0 + 0.1 * length * np.sin(2.0 * t) + rng.normal(0, 0.02 * length, particles)
    z = 0.15 * length * t * t * t + rng.normal(0, 0.03 * length, particles)
    positions = np.stack([0.5 * length * t, y, z], axis=1)
    radii = rng.uniform(0.04, 0.07, particles) * length * (1.0 - 0.5 * np.abs(t))
    return Cloud.from_arrays(name, positions, radii, path=f"/World/{name}",
                             opacity=np.full(particles, opacity))


def sheet(name: str, seed: int, particles: int, size: tuple[float, float], thickness: float,
          opacity: float) -> Cloud:
    """A flat tilted sheet `size` across and `thickness` thick, faint, ragged at its rim."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1.0, 1.0, (particles, 2))
    keep = np.hypot(u[:, 0], u[:, 1]) < 1.0 + 0.15 * np.sin(7.0 * np.arctan2(u[:, 1], u[:, 0]))
    u = u[keep]
    x, z = 0.5 * size[0] * u[:, 0], 0.5 * size[1] * u[:, 1]
    y = 3000.0 + 0.1 * x + rng.normal(0.0, 0.25 * thickness, len(u))
    radii = rng.uniform(0.8, 1.4, len(u)) * thickness
    return Cloud.from_arrays(name, np.stack([x, y, z], axis=1), radii, path=f"/World/{name}",
                             opacity=np.full(len(u), opacity))


def _smooth_noise(points: np.ndarray, rng: np.random.Generator, wavelength: float,
                  waves: int = 12) -> np.ndarray:
    """A smooth random field in [0, 1]: the mean of `waves` plane waves of random direction,
    wavelength `wavelength`·(0.7 … 1.4) and phase (a sum-of-sines noise, not tiled)."""
    directions = rng.normal(size=(waves, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    k = 2.0 * math.pi / (wavelength * rng.uniform(0.7, 1.4, waves))
    phase = rng.uniform(0.0, 2.0 * math.pi, waves)
    value = np.sin(points @ (directions * k[:, None]).T + phase).sum(axis=1)
    return 0.5 + 0.5 * value / math.sqrt(0.5 * waves) / 2.0


def layered(name: str, seed: int, particles: int, size: float, layers: tuple[float, ...],
            thickness: float, cell: float) -> Cloud:
    """Stratocumulus: layers at heights `layers` (m), `thickness` thick, `size` across, broken
    into cells about `cell` wide with clear holes between them (noise below a threshold)."""
    rng = np.random.default_rng(seed)
    out: list[np.ndarray] = []
    while sum(len(o) for o in out) < particles:
        batch = rng.uniform(-0.5, 0.5, (4 * particles, 3)) * np.array([size, 1.0, size])
        batch[:, 1] = rng.choice(np.asarray(layers), len(batch)) + \
            rng.uniform(-0.5, 0.5, len(batch)) * thickness
        field = _smooth_noise(batch * np.array([1.0, 0.0, 1.0]), np.random.default_rng(seed),
                              2.0 * cell)
        out.append(batch[field > 0.5])
    points = np.concatenate(out)[:particles]
    radii = rng.uniform(0.35, 0.6, particles) * thickness
    return Cloud.from_arrays(name, points, radii, path=f"/World/{name}")


def volume_tool(name: str, seed: int, particles: int, half: tuple[float, float, float],
                radius: tuple[float, float], wavelength: float) -> Cloud:
    """Particles where noise × (1 − r²) is dense inside the ellipsoid of `half` axes (r its
    normalised radius); radii from radius[0] at the fringe to radius[1] in the densest parts."""
    rng = np.random.default_rng(seed)
    field_rng_seed = seed + 1
    points: list[np.ndarray] = []
    values: list[np.ndarray] = []
    while sum(len(p) for p in points) < particles:
        batch = rng.uniform(-1.0, 1.0, (4 * particles, 3))
        r2 = (batch ** 2).sum(axis=1)
        batch, r2 = batch[r2 < 1.0], r2[r2 < 1.0]
        world = batch * np.asarray(half)
        density = _smooth_noise(world, np.random.default_rng(field_rng_seed), wavelength) * \
            (1.0 - r2)
        accept = rng.uniform(0.0, 1.0, len(batch)) < (density / 0.75) ** 2
        points.append(world[accept])
        values.append(density[accept])
    world = np.concatenate(points)[:particles]
    density = np.clip(np.concatenate(values)[:particles] / 0.75, 0.0, 1.0)
    radii = radius[0] + (radius[1] - radius[0]) * density
    return Cloud.from_arrays(name, world + np.array([0.0, 1500.0, 0.0]), radii,
                             path=f"/World/{name}")
