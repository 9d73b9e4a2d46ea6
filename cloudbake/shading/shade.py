"""The light pass for every light of a scene: what `bake` and `shade` call."""

from __future__ import annotations

import time
from dataclasses import dataclass

import moderngl
import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light.chords import octave_transmittances
from cloudbake.shading.light.dispatch import light_pass, octave_light_passes
from cloudbake.shading.light.upload import sorted_particles
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_count, octave_lobes, pass_params


@dataclass(frozen=True)
class ShadeResult:
    transmittance: np.ndarray  #: (n_lights, n) I_k,l
    lit: np.ndarray  #: (n_lights, n, 3) L_k,l, the light each particle scatters (pre-phase)
    round_trips: list[int]  #: per light
    seconds: list[float]  #: per light (all its octaves)
    method: str
    #: --model octaves: (n_lights·K, n, 3) aⁱ·L_k,l,i, light-major; `lit` is their sum
    lobes: np.ndarray | None = None

    @property
    def eye_lit(self) -> np.ndarray:
        """The rows the eye pass sums with their phases: one per light (and octave)."""
        return self.lit if self.lobes is None else self.lobes


def shade(ctx: moderngl.Context, cloud: Cloud, lights: list[Light], params: ModelParams,
          method: str = "exact") -> ShadeResult:
    """One light pass per light (README, "Model options"), K per light for --model octaves."""
    if params.model == "octaves":
        return _shade_octaves(ctx, cloud, lights, params, method)
    transmittance, round_trips, seconds = [], [], []
    for light in lights:
        started = time.perf_counter()
        result = light_pass(ctx, cloud, light, params, method)
        seconds.append(time.perf_counter() - started)
        transmittance.append(result.transmittance)
        round_trips.append(int(result.round_trips))
    stacked = np.stack(transmittance) if transmittance else np.zeros((0, len(cloud)))
    return ShadeResult(stacked, lit_colors(cloud, lights, stacked, params), round_trips,
                       seconds, method)


def _shade_octaves(ctx: moderngl.Context, cloud: Cloud, lights: list[Light],
                   params: ModelParams, method: str) -> ShadeResult:
    """K light passes per light; `transmittance` holds octave 0's I_k (shading/octaves.py);
    octaves i ≥ 1 weighed by depth_weights where β is set."""
    k = octave_count(params)
    lobes, first, round_trips, seconds = [], [], [], []
    for light in lights:
        started = time.perf_counter()
        if params.octave_light == "chords":  # no light pass: the chords' sums
            values, through = octave_transmittances(cloud, params, light.direction, k, ctx)
            trips, through = 0, None if params.octave_depth is None else through
        else:
            # Octaves i ≥ 1 and the through transmittance share one sort at their coarser
            # buffer.
            coarse = (sorted_particles(cloud, light, pass_params(params, 1))
                      if k > 1 and len(cloud) else None)
            values, trips, through = octave_light_passes(ctx, cloud, light, params, method,
                                                         coarse,
                                                         through=params.octave_depth is not None)
        lobes += octave_lobes(cloud, light, params, values[:k], through)
        first.append(values[0])
        seconds.append(time.perf_counter() - started)
        round_trips.append(trips)
    n = len(cloud)
    rows = np.stack(lobes) if lobes else np.zeros((0, n, 3))
    lit = rows.reshape(len(lights), k, n, 3).sum(axis=1)
    transmittance = np.stack(first) if first else np.zeros((0, n))
    return ShadeResult(transmittance, lit, round_trips, seconds, method, lobes=rows)
