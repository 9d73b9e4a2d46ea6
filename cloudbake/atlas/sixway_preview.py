"""`preview.png` of a six-way bake: one view relit under four suns beside the positive map."""

from __future__ import annotations

import math

import numpy as np

from cloudbake.atlas.images import srgb_encode
from cloudbake.atlas.preview import (
    _BACKGROUND,
    DEFAULT_VIEWS,
    GAP,
    VIEW_SIZE,
    _contact_sheet,
    _direction,
    _over,
    _sky,
    resample_linear,
)
from cloudbake.atlas.relight import relight
from cloudbake.atlas.runtime import layout_from_manifest

#: Where the four suns stand, as (azimuth offset from the viewer°, elevation°): behind the
#: viewer (the cloud lit from the front), to its right, behind the cloud (against the sun), and
#: high overhead.
SUNS = ((0.0, 30.0), (90.0, 30.0), (180.0, 30.0), (0.0, 80.0))


def preview_view(manifest: dict) -> tuple[float, float]:
    """(azimuth°, elevation°) of the view shown: the first of DEFAULT_VIEWS the layout covers."""
    layout = layout_from_manifest(manifest)
    for azimuth, elevation in DEFAULT_VIEWS:
        if layout.covers(_direction(azimuth, elevation))[0]:
            return azimuth, elevation
    return DEFAULT_VIEWS[0]


def sun_directions(view_azimuth: float) -> np.ndarray:
    """(4, 3) the directions the four suns' light travels (towards the cloud)."""
    return np.array([-_direction(view_azimuth + da, el) for da, el in SUNS])


def compose_sixway_preview(positive: np.ndarray, negative: np.ndarray, manifest: dict,
                           exposure: float = 1.0) -> np.ndarray:
    """(H, W, 4) uint8 sRGB: the view relit under SUNS (2 × 2) and the positive map's sheet;
    the relit views at `exposure` (the bake's factor on its 8-bit outputs)."""
    layout = layout_from_manifest(manifest)
    azimuth, elevation = preview_view(manifest)
    view = _direction(azimuth, elevation)
    if layout.listed is not None:  # explicit frames (a sprite): the first, suns round it
        view = layout.listed.reshape(-1, 3)[0]
        azimuth = math.degrees(math.atan2(view[2], view[0]))
    panel = 2 * VIEW_SIZE + GAP
    sheet = _contact_sheet(np.asarray(positive, dtype=np.float32), panel)
    width = GAP + 2 * (VIEW_SIZE + GAP) + sheet.shape[1] + GAP
    height = GAP + max(panel, sheet.shape[0]) + GAP
    canvas = np.broadcast_to(_BACKGROUND, (height, width, 3)).copy()
    for k, sun in enumerate(sun_directions(azimuth)):
        lit = relight(positive, negative, manifest, sun, view=view)
        lit[..., :3] *= exposure
        y = GAP + (k // 2) * (VIEW_SIZE + GAP)
        x = GAP + (k % 2) * (VIEW_SIZE + GAP)
        canvas[y : y + VIEW_SIZE, x : x + VIEW_SIZE] = _over(resample_linear(lit, VIEW_SIZE),
                                                             _sky(VIEW_SIZE))
    x0 = GAP + 2 * (VIEW_SIZE + GAP)
    canvas[GAP : GAP + sheet.shape[0], x0 : x0 + sheet.shape[1]] = sheet
    encoded = np.rint(srgb_encode(canvas) * 255.0).astype(np.uint8)
    return np.concatenate([encoded, np.full((height, width, 1), 255, np.uint8)], axis=-1)
