"""The light pass, once per directional light (Harris & Lastra 2001, the light pass).

`light_pass` picks a method; every method takes its texel ranges from light/buffer.py and
returns I_k in the cloud's original particle order:

- "exact": the sequential recurrence kept on the device (light/exact.py): one round trip;
- "readback": the seed's way, one patch read back per particle (light/readback.py);
- "slices": approximate, K depth slices each reading the buffer as it was before the slice.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.scene import Cloud, Light
from cloudbake.shading.light.exact import exact_light_pass
from cloudbake.shading.light.readback import readback_light_pass
from cloudbake.shading.light.slices import sliced_light_pass
from cloudbake.shading.light.upload import sorted_particles, unsort
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_count, octave_exponent, octave_particles

METHODS = ("exact", "readback", "slices")
#: From this many octaves on, the octaves share one 4-channel light pass: on llvmpipe that pass
#: costs ~3.3× a one-channel pass (2000 and 10 000 particles, under load), so 2 and 3 octaves
#: are as cheap or cheaper as passes of their own (README, "Multiple scattering by octaves").
SHARED_FROM = 4


@dataclass(frozen=True)
class LightPassResult:
    transmittance: np.ndarray  #: (n,) float64 I_k, in the cloud's original particle order
    round_trips: int  #: device → host read-backs the method waited for
    method: str
    levels: int | None  #: sequential steps on the device (None where not meaningful)


def _all_one_point(cloud: Cloud) -> bool:
    """A bounding sphere of radius 0 (radii all 0, one position), without computing the sphere
    twice (light_geometry does; it costs ~12 ms per 100k particles)."""
    return not np.any(cloud.radii > 0) and not np.ptp(cloud.positions, axis=0).any()


def light_pass(
    ctx: moderngl.Context,
    cloud: Cloud,
    light: Light,
    params: ModelParams,
    method: str = "exact",
    *,
    slices: int = 16,
    octave: int = 0,
) -> LightPassResult:
    """I_k of every particle of `cloud` under `light` (Harris & Lastra 2001, the light pass);
    `octave` i > 0: the light pass of octave i of `--model octaves` (shading/octaves.py)."""
    if method not in METHODS:
        raise CloudbakeError(f"unknown light-pass method {method!r}; choose one of {METHODS}")
    n = len(cloud)
    if not params.attenuation or n == 0 or _all_one_point(cloud):
        # No self-shadowing (or nothing that can cast a shadow): every particle sees I0 = 1.
        return LightPassResult(np.ones(n), 0, method, None)
    particles = octave_particles(sorted_particles(cloud, light, params), cloud, params, octave)
    if method == "exact":
        values, round_trips, levels = exact_light_pass(ctx, particles)
    elif method == "readback":
        values, round_trips, levels = readback_light_pass(ctx, particles)
    else:
        values, round_trips, levels = sliced_light_pass(ctx, particles, slices)
    return LightPassResult(unsort(values, particles.order), round_trips, method, levels)


def octave_light_passes(ctx: moderngl.Context, cloud: Cloud, light: Light, params: ModelParams,
                        method: str = "exact") -> tuple[np.ndarray, int]:
    """((K, n) I_k of every octave of --model octaves, round trips) under `light`.

    Where every octave splats the same colour (the model's forward factor f is set), the
    method is exact and K ≥ SHARED_FROM, up to four octaves share one light buffer, one per
    channel, in one pass: each channel's I_k equal that octave's own light pass, bit for bit
    (light_exact.comp.glsl, CHANNELS4).
    """
    k = octave_count(params)
    n = len(cloud)
    shared = method == "exact" and params.octave_forward is not None and k >= SHARED_FROM
    if not shared or not params.attenuation or n == 0 or _all_one_point(cloud):
        results = [light_pass(ctx, cloud, light, params, method, octave=i) for i in range(k)]
        return (np.stack([r.transmittance for r in results]),
                sum(int(r.round_trips) for r in results))
    particles = octave_particles(sorted_particles(cloud, light, params), cloud, params, 0)
    out, trips = np.empty((k, n)), 0
    for first in range(0, k, 4):
        chunk = tuple(octave_exponent(params, i) for i in range(first, min(first + 4, k)))
        values, round_trips, _ = exact_light_pass(ctx, particles, exponents=chunk)
        for c in range(len(chunk)):
            out[first + c] = unsort(values[:, c], particles.order)
        trips += round_trips
    return out, trips
