"""The wide radiance reference set: 16 clouds of 5 characters, 32 suns, 192 views, 4 folds.

Where the older set (reference/suite.py) has six clouds under two suns, this one is wide
enough to judge a model on clouds nobody fitted (issue 23): every cloud has a character, two
suns of its own (elevations 5° … 85°, azimuths spread), and six views per sun:

- "front": the sun behind the viewer; "silver": backlit, 20° off the sun (silver lining);
- "side": level, at right angles to the sun; "shadowed": 135° from the sun;
- "below": from under the cloud; "above": from over it.

Cross-validation is by cloud: FOLDS folds, assigned by character (clouds of one character are
dealt round the folds in turn, continuing from fold to fold across characters), so each fold
holds a mix of characters. Everything is a function of this file: benchmarks/render_wide.py
renders it into tests/references_wide/ (reference/wide_render.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cloudbake.reference import wide_clouds as wc
from cloudbake.reference.suite import view_direction
from cloudbake.scene import Cloud, Light
from cloudbake.views.camera import frame_up

FOLDS = 4
CHARACTERS = ("generator", "dense", "thin", "layered", "volume")
VIEWS = ("front", "silver", "side", "shadowed", "below", "above")
#: The size the images are rendered at, and the box factor the errors are measured after
#: (bench/radiance.py's EVAL_DOWNSAMPLE: 48 px → 24 px).
SIZE, EVAL_FACTOR = 48, 2
#: The most Monte Carlo noise a committed view may keep (relative RMS at the evaluation size).
NOISE_LIMIT = 0.08


@dataclass(frozen=True)
class WideCloud:
    """One cloud of the set: its character, how it is built, and its two suns (elev°, azim°)."""

    name: str
    character: str
    builder: Callable[..., Cloud]  #: a function of wide_clouds.py, called (name, *args)
    args: tuple
    suns: tuple[tuple[float, float], tuple[float, float]]

    def build(self) -> Cloud:
        return self.builder(self.name, *self.args)

    @property
    def recipe(self) -> str:
        """How the cloud is built, as the index records it."""
        return f"wide_clouds.{self.builder.__name__}({self.name!r}, " + \
            ", ".join(repr(a) for a in self.args) + ")"


CLOUDS = (
    WideCloud("gen_cumulus_a", "generator", wc.generated, ("cumulus", 101, 600),
              ((35.0, 225.0), (75.0, 40.0))),
    WideCloud("gen_cumulus_b", "generator", wc.generated, ("cumulus", 102, 2500),
              ((15.0, 300.0), (55.0, 130.0))),
    WideCloud("gen_stratus", "generator", wc.generated, ("stratus", 103, 3000, 0.6),
              ((25.0, 10.0), (65.0, 200.0))),
    WideCloud("gen_field_member", "generator", wc.generated, ("field", 104, 4000),
              ((45.0, 160.0), (85.0, 330.0))),
    WideCloud("heap_a", "dense", wc.heap, (201, 450, (420.0, 300.0, 380.0), (90.0, 170.0)),
              ((49.0, 70.0), (10.0, 250.0))),
    WideCloud("heap_b", "dense", wc.heap, (202, 1500, (1000.0, 550.0, 800.0), (120.0, 220.0)),
              ((30.0, 190.0), (70.0, 10.0))),
    WideCloud("tower_a", "dense", wc.tower, (203, 600, 450.0, 1100.0, (90.0, 140.0)),
              ((20.0, 120.0), (60.0, 290.0))),
    WideCloud("tower_b", "dense", wc.tower, (204, 2000, 800.0, 1900.0, (110.0, 180.0)),
              ((40.0, 340.0), (80.0, 150.0))),
    WideCloud("wisp_a", "thin", wc.wisp, (301, 300, 1000.0, 0.25),
              ((5.0, 90.0), (45.0, 270.0))),
    WideCloud("wisp_b", "thin", wc.wisp, (302, 800, 2000.0, 0.15),
              ((25.0, 210.0), (65.0, 30.0))),
    WideCloud("sheet", "thin", wc.sheet, (303, 1400, (1500.0, 1000.0), 45.0, 0.2),
              ((15.0, 60.0), (55.0, 240.0))),
    WideCloud("strato_a", "layered", wc.layered, (401, 1500, 1800.0, (900.0,), 220.0, 260.0),
              ((10.0, 170.0), (50.0, 350.0))),
    WideCloud("strato_b", "layered", wc.layered,
              (402, 4000, 2000.0, (800.0, 1250.0), 160.0, 200.0),
              ((35.0, 280.0), (75.0, 100.0))),
    WideCloud("vol_a", "volume", wc.volume_tool,
              (501, 1000, (300.0, 200.0, 260.0), (20.0, 70.0), 220.0),
              ((5.0, 20.0), (40.0, 200.0))),
    WideCloud("vol_b", "volume", wc.volume_tool,
              (502, 3000, (700.0, 380.0, 550.0), (30.0, 110.0), 450.0),
              ((20.0, 230.0), (60.0, 50.0))),
    WideCloud("vol_c", "volume", wc.volume_tool,
              (503, 5000, (1000.0, 400.0, 600.0), (30.0, 120.0), 600.0),
              ((30.0, 110.0), (85.0, 290.0))),
)
#: The order views are rendered in: every cloud gets these (sun, view) pairs in turn, so a
#: stopped render has a little of every cloud rather than all of a few.
PRIORITY = (
    (0, "silver"), (1, "side"), (0, "front"), (1, "below"), (0, "above"), (1, "shadowed"),
    (1, "front"), (0, "side"), (1, "silver"), (0, "below"), (1, "above"), (0, "shadowed"),
)


@dataclass(frozen=True)
class WideView:
    """One view of the set."""

    cloud: str
    sun: int  #: 0 or 1: which of the cloud's suns
    view: str
    number: int  #: its place in the definition order (cloud, sun, view): its seeds
    direction: np.ndarray  #: (3,) unit, cloud → viewer
    up: np.ndarray

    @property
    def label(self) -> str:
        return f"{self.cloud}-sun{self.sun}-{self.view}"


def wide_cloud(name: str) -> WideCloud:
    """The entry `name` of CLOUDS."""
    for entry in CLOUDS:
        if entry.name == name:
            return entry
    raise KeyError(name)


def wide_sun(name: str, sun: int) -> Light:
    """The white unit-irradiance sun `sun` (0 or 1) of cloud `name`."""
    elevation, azimuth = wide_cloud(name).suns[sun]
    e, a = math.radians(elevation), math.radians(azimuth)
    towards_sun = np.array([math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a)])
    return Light(name=f"{name}-sun{sun}", path="", direction=-towards_sun, color=np.ones(3))


def wide_direction(light: Light, view: str) -> np.ndarray:
    """The direction (cloud → viewer) of one of VIEWS: suite.py's five, and "above"."""
    if view != "above":
        return view_direction(light, view)
    d = np.array([-0.1, 1.0, 0.15])
    return d / np.linalg.norm(d)


def wide_views() -> list[WideView]:
    """Every view of the set in PRIORITY order (numbers from the definition order)."""
    number = {(c.name, s, v): i for i, (c, s, v) in enumerate(
        (c, s, v) for c in CLOUDS for s in (0, 1) for v in VIEWS)}
    out = []
    for sun, view in PRIORITY:
        for entry in CLOUDS:
            d = wide_direction(wide_sun(entry.name, sun), view)
            out.append(WideView(entry.name, sun, view, number[(entry.name, sun, view)], d,
                                frame_up(d)))
    return out


def fold_of() -> dict[str, int]:
    """{cloud: fold}: clouds grouped by character (CHARACTERS order), dealt round the folds."""
    ordered = [c.name for ch in CHARACTERS for c in CLOUDS if c.character == ch]
    return {name: i % FOLDS for i, name in enumerate(ordered)}


def elevation_band(elevation: float) -> str:
    """The table's sun band: low (< 25°), mid (25°–55°), high (> 55°)."""
    return "low" if elevation < 25.0 else "mid" if elevation <= 55.0 else "high"
