"""The committed radiance reference set: clouds of different character, suns, views, the split.

Six clouds (the generator's cumulus and stratus, one cloud of a generated field, a dense tower,
a thin wisp, and the older 300-particle reference cumulus), each under two suns, each seen
from five directions that matter for clouds:

- "front": the sun behind the viewer (light back-scattered towards the eye);
- "silver": the sun behind the cloud, 20° off the viewer's axis (forward scattering, the
  silver lining);
- "side": at right angles to the sun, level;
- "shadowed": 135° from the sun: mostly the side facing away from it;
- "below": from under the cloud (its base, lit only by light scattered through it).

The split is by cloud, fixed here: FITTING clouds are the only ones any constant is fitted on;
HELD_OUT clouds (never a view of a fitted cloud) judge the fit. Everything is deterministic:
the set is a function of this file alone (benchmarks/render_suite.py renders it into
tests/references/ with an index.json that records every input and the command).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cloudbake.generate import generate
from cloudbake.reference.cache import reference_cloud
from cloudbake.scene import Cloud, Light
from cloudbake.views.camera import frame_up

#: Clouds whose views fit constants, and clouds whose views only judge them.
FITTING = ("cumulus", "stratus", "tower", "heap")
HELD_OUT = ("field_member", "wisp")
#: (name, elevation°, azimuth°) of the suns; the light travels away from that point in the sky.
SUNS = (("sun35", 35.0, 225.0), ("sun65", 65.0, 100.0))
VIEWS = ("front", "silver", "side", "shadowed", "below")
#: Images are judged after a further box filter of this many texels a side (48 → 24 px),
#: which halves the Monte Carlo noise (README, "Radiance against held-out path-traced views").
EVAL_DOWNSAMPLE = 2
#: spp of each view × the set's base spp: light scattered back or sideways by a forward-peaked
#: phase comes from rare paths (noisy); forward scattering converges fast.
SPP_FACTOR = {"front": 2.0, "shadowed": 2.0, "side": 1.0, "below": 1.0, "silver": 0.5}
SIZE = 48


@dataclass(frozen=True)
class SuiteView:
    """One reference image: which cloud, which sun, which view."""

    cloud: str
    sun: str
    view: str
    direction: np.ndarray  #: (3,) unit, cloud → viewer
    up: np.ndarray  #: (3,) the frame's up

    @property
    def label(self) -> str:
        return f"{self.cloud}-{self.sun}-{self.view}"

    @property
    def split(self) -> str:
        return "fitting" if self.cloud in FITTING else "held_out"


def sun_light(name: str) -> Light:
    """The white unit-irradiance sun `name` of SUNS."""
    _, elevation, azimuth = next(s for s in SUNS if s[0] == name)
    e, a = math.radians(elevation), math.radians(azimuth)
    towards_sun = np.array([math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a)])
    return Light(name=name, path="", direction=-towards_sun, color=np.ones(3))


def _tower(seed: int = 11, particles: int = 350) -> Cloud:
    """A dense column ~500 m wide and ~1400 m tall: deep particle stacks, opacity near 1."""
    rng = np.random.default_rng(seed)
    height = rng.uniform(0.0, 1.0, particles)
    angle = rng.uniform(0.0, 2.0 * math.pi, particles)
    reach = np.sqrt(rng.uniform(0.0, 1.0, particles)) * 250.0 * (1.0 - 0.3 * height)
    positions = np.stack([reach * np.cos(angle), 1000.0 + 1400.0 * height,
                          reach * np.sin(angle)], axis=1)
    radii = rng.uniform(110.0, 170.0, particles)
    return Cloud.from_arrays("tower", positions, radii, path="/World/tower")


def _wisp(seed: int = 12, particles: int = 120) -> Cloud:
    """A thin curved streak ~1.2 km long, faint (displayOpacity 0.25)."""
    rng = np.random.default_rng(seed)
    t = rng.uniform(-1.0, 1.0, particles)
    y = 2000.0 + 120.0 * np.sin(2.0 * t) + rng.normal(0, 25, particles)
    z = 150.0 * t * t + rng.normal(0, 40, particles)
    positions = np.stack([600.0 * t, y, z], axis=1)
    radii = rng.uniform(50.0, 90.0, particles) * (1.0 - 0.5 * np.abs(t))
    return Cloud.from_arrays("wisp", positions, radii, path="/World/wisp",
                             opacity=np.full(particles, 0.25))


def _generated(kind: str, seed: int, particles: int, index: int = 0) -> Cloud:
    return generate(kind, seed, particles)[0][index]


def suite_cloud(name: str) -> Cloud:
    """The cloud `name` of FITTING + HELD_OUT (deterministic)."""
    if name == "cumulus":
        return _generated("cumulus", 1, 300)
    if name == "stratus":
        return _generated("stratus", 2, 400)
    if name == "field_member":
        return _generated("field", 3, 1500, index=0)
    if name == "tower":
        return _tower()
    if name == "wisp":
        return _wisp()
    if name == "heap":
        return reference_cloud()
    raise KeyError(name)


def _rotate_towards(axis: np.ndarray, other: np.ndarray, degrees: float) -> np.ndarray:
    """`axis` turned by `degrees` in the plane it spans with `other`."""
    side = other - (other @ axis) * axis
    side /= np.linalg.norm(side)
    t = math.radians(degrees)
    return math.cos(t) * axis + math.sin(t) * side


def view_direction(light: Light, view: str) -> np.ndarray:
    """The direction (cloud → viewer) of one of VIEWS under `light`."""
    travel = np.asarray(light.direction, float)
    level = np.array([-travel[2], 0.0, travel[0]])  # horizontal, at right angles to the sun
    level /= np.linalg.norm(level)
    if view == "front":
        d = -travel
    elif view == "silver":
        d = _rotate_towards(travel, np.array([0.0, 1.0, 0.0]), 20.0)
    elif view == "side":
        d = level
    elif view == "shadowed":
        d = _rotate_towards(travel, level, 45.0)
    elif view == "below":
        d = np.array([0.15, -1.0, 0.1])
    else:
        raise KeyError(view)
    return d / np.linalg.norm(d)


def suite_views(clouds: tuple[str, ...] = FITTING + HELD_OUT) -> list[SuiteView]:
    """Every view of the set, clouds in the order given, then suns, then VIEWS."""
    out = []
    for cloud in clouds:
        for sun, _, _ in SUNS:
            for view in VIEWS:
                d = view_direction(sun_light(sun), view)
                out.append(SuiteView(cloud, sun, view, d, frame_up(d)))
    return out
