"""The light pass for every light of a scene: what `bake` and `shade` call."""

from __future__ import annotations

import time
from dataclasses import dataclass

import moderngl
import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.model import ModelParams


@dataclass(frozen=True)
class ShadeResult:
    transmittance: np.ndarray  #: (n_lights, n) I_k,l
    lit: np.ndarray  #: (n_lights, n, 3) L_k,l, the light each particle scatters (pre-phase)
    round_trips: list[int]  #: per light
    seconds: list[float]  #: per light
    method: str


def shade(ctx: moderngl.Context, cloud: Cloud, lights: list[Light], params: ModelParams,
          method: str = "exact") -> ShadeResult:
    """One light pass per light (README, "Model options")."""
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
