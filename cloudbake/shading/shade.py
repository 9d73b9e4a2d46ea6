"""Shade a cloud: one light pass per light, then the lit colours (spec/shading.md)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import moderngl
import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light_pass import light_pass
from cloudbake.shading.model import ModelParams


@dataclass(frozen=True)
class ShadeResult:
    transmittance: np.ndarray  #: (n_lights, n) I_k,l
    lit: np.ndarray  #: (n_lights, n, 3) L_k,l
    round_trips: list[int]  #: per light
    seconds: list[float]  #: wall time of each light pass


def shade(
    ctx: moderngl.Context,
    cloud: Cloud,
    lights: Sequence[Light],
    params: ModelParams,
    method: str = "exact",
) -> ShadeResult:
    """Light passes for every light and the resulting L_k,l."""
    n = len(cloud)
    transmittance = np.empty((len(lights), n))
    round_trips, seconds = [], []
    for index, light in enumerate(lights):
        start = time.perf_counter()
        result = light_pass(ctx, cloud, light, params, method)
        seconds.append(time.perf_counter() - start)
        transmittance[index] = result.transmittance
        round_trips.append(result.round_trips)
    lit = lit_colors(cloud, lights, transmittance, params)
    return ShadeResult(transmittance, lit, round_trips, seconds)
