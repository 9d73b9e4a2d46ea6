"""Six-way lightmap files (`--maps six-way`) and what the manifest says about them.

Two images per cloud, tiled exactly like atlas.png / atlas.exr (so the manifest's frames serve
all of them): sixway_positive (R, G, B = lit from +x right, +y up, +z back; A = opacity) and
sixway_negative (R, G, B = from −x left, −y down, −z front; A = the emissive mask, 0), in each
frame's own basis (Unity's six-way convention: Unity-Technologies/Graphics,
com.unity.visualeffectgraph/Documentation~/six-way-lighting.md).

EXR: half float, linear, premultiplied by the opacity (the negative map too, by positive's
alpha). PNG: 16-bit, linear (no transfer curve: import with sRGB off), alpha as --alpha says;
values above 1 are clipped and counted in the report.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path

import numpy as np

from cloudbake.atlas.images import _EMPTY_ALPHA, _PNG_ATTRIBUTES, _write, dilate, write_exr

POSITIVE, NEGATIVE = "sixway_positive", "sixway_negative"
MAPS = (POSITIVE, NEGATIVE)
#: The fast route's documented tolerance against the exact route (README, "Relightable
#: frames"): RMS over an atlas of the maps' premultiplied RGBA, and the worst texel.
FAST_RMS_TOLERANCE = 0.01
FAST_MAX_TOLERANCE = 0.15
_CHANNELS = {
    POSITIVE: {"r": "+x: lit from the right", "g": "+y: lit from the top",
               "b": "+z: lit from the back (the light behind the cloud, towards the camera)",
               "a": "opacity"},
    NEGATIVE: {"r": "-x: lit from the left", "g": "-y: lit from the bottom",
               "b": "-z: lit from the front (from the camera's side)",
               "a": "emissive mask (0: clouds do not glow)"},
}
BASIS_RULE = ("per frame, from its direction d (cloud → viewer) and up u: x = right = "
              "normalise(u × d), y = up = d × x, z = back = −d (away from the capture camera)")
RUNTIME_RULE = ("d = the unit direction towards the light in the frame's basis; w_i = "
                "positive_i where d_i ≥ 0, else negative_i; T = Σ d_i² w_i; colour = T × light "
                "colour × value_scale, plus the ambient (model.ambient × opacity)")
UNIT_LIGHT = ("each value is the frame under one grey light of colour 1 (a sun of irradiance π: "
              "a lit white Lambertian surface would be 1) from that axis alone: same model, "
              "light pass and eye pass as the colour atlas, no ambient, untinted (multiply by "
              "the particles' displayColor as the engine's base colour)")


def sixway_section(formats: Sequence[str], alpha: str, route: str) -> dict:
    """The manifest's `maps` entry of a six-way bake."""
    images = {}
    for name in MAPS:
        if "exr" in formats:
            images[f"{name}.exr"] = {"alpha": "premultiplied", "color_space": "linear",
                                     "pixel_type": "half"}
        if "png" in formats:
            images[f"{name}.png"] = {"alpha": alpha, "color_space": "linear", "bits": 16}
    return {"six-way": {
        "images": images, "channels": _CHANNELS, "basis": BASIS_RULE, "runtime": RUNTIME_RULE,
        "unit_light": UNIT_LIGHT, "unit_irradiance": round(math.pi, 6), "value_scale": 1.0,
        "method": route,
        "fast_tolerance": {"rms": FAST_RMS_TOLERANCE, "max": FAST_MAX_TOLERANCE},
        "premultiplied_by": "sixway_positive's alpha (the negative map's own alpha is 0)",
    }}


def sixway_pixels(maps: dict[str, np.ndarray], alpha: str) -> tuple[dict[str, np.ndarray], int]:
    """{name: (H, W, 4) uint16} the PNG values (linear, 0..1, alpha straight or premultiplied)
    and how many colour values were over 1 (clipped).

    Straight: colour divided by positive's alpha and push-pull dilated into empty texels (as
    atlas.png), both maps' six channels at once: they share the opacity and so the holes."""
    positive = np.asarray(maps[POSITIVE], dtype=np.float32)
    negative = np.asarray(maps[NEGATIVE], dtype=np.float32)
    opacity = positive[..., 3]
    colour = np.concatenate([positive[..., :3], negative[..., :3]], axis=-1)
    if alpha == "straight":
        colour = _straight_dilated(colour, opacity)
    clipped = int(np.count_nonzero(colour > 1.0))
    codes = _to_uint16(colour)
    alpha_codes = _to_uint16(opacity)
    out = {}
    for name, channels, a in ((POSITIVE, slice(0, 3), alpha_codes),
                              (NEGATIVE, slice(3, 6), np.zeros_like(alpha_codes))):
        out[name] = np.concatenate([codes[..., channels], a[..., None]], axis=-1)
    return out, clipped


def _straight_dilated(colour: np.ndarray, opacity: np.ndarray) -> np.ndarray:
    """dilate(colour / opacity, filled), value for value, without its full-size temporaries:
    the first push (2 × 2 block means of the filled texels) and the last pull (each hole takes
    its block's value) are done here in place, the coarser levels by dilate()."""
    filled = opacity > _EMPTY_ALPHA
    inverse = np.where(filled, 1.0 / np.where(filled, opacity, 1.0), 0.0).astype(np.float32)
    colour *= inverse[..., None]  # straight where filled, 0 in the holes
    h, w = filled.shape
    if h % 2 or w % 2 or filled.all() or not filled.any():
        return dilate(colour, filled)
    blocks = [(slice(dy, None, 2), slice(dx, None, 2)) for dy in (0, 1) for dx in (0, 1)]
    sums = colour[blocks[0]] + colour[blocks[1]]  # ((a + b) + c) + d, as images._push sums
    sums += colour[blocks[2]]
    sums += colour[blocks[3]]
    counts = sum((filled[b].astype(np.float32) for b in blocks[1:]),
                 filled[blocks[0]].astype(np.float32))
    coarse_filled = counts > 0
    coarse = np.where(coarse_filled[..., None], sums / np.maximum(counts, 1.0)[..., None], 0.0)
    coarse = dilate(coarse.astype(np.float32), coarse_filled)
    for block in blocks:
        holes = ~filled[block]
        colour[block][holes] = coarse[holes]
    return colour


def _to_uint16(values: np.ndarray) -> np.ndarray:
    scaled = np.clip(values, 0.0, 1.0)
    scaled *= 65535.0
    return np.rint(scaled, out=scaled).astype(np.uint16)


def write_sixway_exr(folder: Path, maps: dict[str, np.ndarray]) -> None:
    """sixway_positive.exr and sixway_negative.exr into `folder`."""
    for name in MAPS:
        write_exr(folder / f"{name}.exr", maps[name])


def write_sixway_png(folder: Path, maps: dict[str, np.ndarray], alpha: str) -> dict:
    """sixway_positive.png and sixway_negative.png into `folder`; the report's facts."""
    pixels_of, clipped = sixway_pixels(maps, alpha)
    for name, pixels in pixels_of.items():
        _write(folder / f"{name}.png", pixels, "uint16",
               {"oiio:UnassociatedAlpha": 1, "oiio:ColorSpace": "linear", **_PNG_ATTRIBUTES})
    return {"sixway_png_clipped_values": clipped}


def sixway_jobs(folder: Path, maps: dict[str, np.ndarray], formats: Sequence[str],
                alpha: str) -> list[Callable[[], object]]:
    """The six-way files of one atlas into `folder`, as independent jobs (PNG first)."""
    jobs: list[Callable[[], object]] = []
    if "png" in formats:
        jobs.append(partial(write_sixway_png, folder, maps, alpha))
    if "exr" in formats:
        jobs.append(partial(write_sixway_exr, folder, maps))
    return jobs
