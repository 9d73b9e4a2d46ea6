"""Six-way relighting in numpy, the way engines do it (README, "Relightable frames").

Unity's runtime (Unity-Technologies/Graphics, com.unity.render-pipelines.universal/
ShaderLibrary/SixWayLighting.hlsl, SixWayLightBlend; HDRP's SixWaySmokeLit.hlsl,
EvaluateBSDF): the light's direction in the frame's basis d, the weights
w_i = d_i ≥ 0 ? rightTopBack_i : leftBottomFront_i, T = Σ d_i² w_i, times the light's colour.
Here the frame's basis is its own (x right, y up, z back, away from the capture camera), so a
reconstructed view relights each of its frames in that frame's basis, then blends them with
the impostor runtime's weights (atlas/runtime.py).
"""

from __future__ import annotations

import numpy as np

from cloudbake.atlas.parallax import marched, reprojected, spread_like, target_basis
from cloudbake.atlas.runtime import (
    blend_view,
    cloud_section,
    frame_bases,
    frame_image,
    frame_rects,
)
from cloudbake.shading.sixway.axes import sixway_basis, towards_light


def relight_frame(positive: np.ndarray, negative: np.ndarray, basis: np.ndarray,
                  light_direction: np.ndarray, light_colour=(1.0, 1.0, 1.0),
                  ambient: float = 0.0, base_colour=(1.0, 1.0, 1.0)) -> np.ndarray:
    """(h, w, 4) premultiplied RGBA of one frame's maps under a light travelling along
    `light_direction` with `light_colour`, plus `ambient` × opacity (the model's ambient term),
    all times `base_colour` (Unity's Base Color: the particles' displayColor, which the maps
    leave out; exact for a cloud of one tint)."""
    d = towards_light(basis, light_direction)
    pos = np.asarray(positive, dtype=np.float64)
    neg = np.asarray(negative, dtype=np.float64)
    weights = np.where(d >= 0.0, pos[..., :3], neg[..., :3])
    transmission = weights @ (d * d)
    alpha = pos[..., 3:4]
    rgb = transmission[..., None] * np.asarray(light_colour, dtype=np.float64) + ambient * alpha
    return np.concatenate([rgb * np.asarray(base_colour, dtype=np.float64), alpha], axis=-1)


def _frame_bases(section: dict) -> dict[tuple[int, int], np.ndarray]:
    return {(f["row"], f["col"]): sixway_basis(np.array(f["direction"]), np.array(f["up"]))
            for f in section["frames"]}


def relight(positive_atlas: np.ndarray, negative_atlas: np.ndarray, manifest: dict,
            light_direction: np.ndarray, light_colour=(1.0, 1.0, 1.0), *,
            view: np.ndarray | None = None, frame: tuple[int, int] | None = None,
            ambient: float | None = None, base_colour=(1.0, 1.0, 1.0),
            cloud: str | None = None, depth: np.ndarray | None = None,
            spread: np.ndarray | None = None) -> np.ndarray:
    """A frame (`frame` = (row, col)) or a reconstructed view (`view`: unit, cloud → viewer)
    of a six-way bake under a light travelling along `light_direction`, premultiplied RGBA.

    `ambient` defaults to the bake's own (the manifest's model.ambient); `base_colour` is the
    particles' tint (see relight_frame). The atlases are the
    EXR's values (linear, premultiplied); `cloud`: which cloud of a packed manifest.
    `depth` (the depth atlas, as reconstruct takes it): a view's frames are relit, then
    reprojected into it through their depth (atlas/parallax.py; relighting is linear in the
    maps, so this is also relighting the reprojected maps). `spread` too (the spread atlas):
    each relit frame is marched as a volume instead (atlas/parallax.marched), as the page's
    sixway.frag.glsl relights each step's maps.
    """
    if (view is None) == (frame is None):
        raise ValueError("give one of view= or frame=")
    section = cloud_section(manifest, cloud)
    if ambient is None:
        ambient = float(manifest["cloudbake"]["model"]["ambient"])
    rects, bases = frame_rects(manifest, cloud), _frame_bases(section)

    def one(row_col: tuple[int, int]) -> np.ndarray:
        rect = rects[row_col]
        return relight_frame(frame_image(positive_atlas, rect), frame_image(negative_atlas, rect),
                             bases[row_col], light_direction, light_colour, ambient,
                             base_colour)

    if frame is not None:
        return one(tuple(frame))
    if depth is None:
        return blend_view(manifest, view, one, cloud)
    depth = np.asarray(depth)
    depth = depth[..., 0] if depth.ndim == 3 else depth
    target, frames = target_basis(np.asarray(view, dtype=np.float64)), frame_bases(manifest, cloud)
    size = next(iter(rects.values()))[2]
    if spread is not None:
        spread = spread_like(depth, spread)
        return blend_view(manifest, view, lambda rc: marched(
            one(rc), frame_image(depth, rects[rc]), frame_image(spread, rects[rc]), target,
            frames[rc], size), cloud)
    return blend_view(manifest, view, lambda rc: reprojected(
        one(rc), frame_image(depth, rects[rc]), target, frames[rc], size), cloud)
