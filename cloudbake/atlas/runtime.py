"""The engine side in numpy: an impostor for any view direction from an atlas and its manifest
(README, "Output"), the way engines draw it.

Like Amplify Impostors: the grid cell's triangle holding the view's grid coordinate gives
three frames and barycentric weights; their content rects are blended, as they are, or (given
the depth map) each reprojected into the view through its depth first, or (given the spread
map too) each marched as a volume (atlas/parallax.py).
A packed manifest (`--pack`) holds several clouds: name the one to draw with `cloud=`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cloudbake.atlas.manifest import is_packed, packed_cloud
from cloudbake.atlas.parallax import (
    MARCH_STEPS,
    PARALLAX_STEPS,
    marched,
    reprojected,
    spread_like,
    target_basis,
)
from cloudbake.views.camera import view_basis
from cloudbake.views.layouts import Layout, make_layout


def cloud_section(manifest: dict, cloud: str | None = None) -> dict:
    """The part of `cloudbake` that describes one cloud (layout, frames, tile, bounds…).

    `cloud` (name or prim path) may be left out for a single-cloud manifest, or a packed one
    holding one cloud; a packed manifest of several clouds needs it (ValueError otherwise).
    """
    section = manifest["cloudbake"]
    if not is_packed(manifest):
        if cloud is not None and cloud not in (section["cloud"]["name"], section["cloud"]["prim"]):
            raise ValueError(f"this manifest holds {section['cloud']['name']!r}, not {cloud!r}")
        return section
    if cloud is None:
        if len(section["clouds"]) == 1:
            return section["clouds"][0]
        names = ", ".join(c["cloud"]["name"] for c in section["clouds"])
        raise ValueError(f"a packed manifest of several clouds needs cloud= (one of {names})")
    try:
        return packed_cloud(manifest, cloud)
    except KeyError as exc:
        raise ValueError(exc.args[0]) from None


def layout_from_manifest(manifest: dict, cloud: str | None = None) -> Layout:
    """The Layout a manifest's `cloudbake.layout` (and, for explicit, its frames) describes."""
    section = cloud_section(manifest, cloud)
    spec = section["layout"]
    if spec["name"] == "explicit":
        records = sorted(section["frames"], key=lambda f: (f["row"], f["col"]))
        frames = np.array([f["direction"] for f in records], dtype=np.float64)
    else:
        frames = (spec["cols"], spec["rows"])
    layout = make_layout(spec["name"], frames, spec["convention"])
    if (layout.cols, layout.rows) != (spec["cols"], spec["rows"]):
        raise ValueError("the manifest's grid size does not match its layout")
    return layout


def frame_rects(manifest: dict, cloud: str | None = None
                ) -> dict[tuple[int, int], tuple[int, int, int, int]]:
    """(row, col) → content rect (x, y, w, h), y from the top, from the TexturePacker frames."""
    rects = {}
    for record in cloud_section(manifest, cloud)["frames"]:
        r = manifest["frames"][record["name"]]["frame"]
        rects[(record["row"], record["col"])] = (r["x"], r["y"], r["w"], r["h"])
    return rects


def frame_image(atlas: np.ndarray, rect: tuple[int, int, int, int]) -> np.ndarray:
    x, y, w, h = rect
    return atlas[y : y + h, x : x + w]


def reconstruct(atlas: np.ndarray, manifest: dict, direction: np.ndarray,
                cloud: str | None = None, depth: np.ndarray | None = None,
                steps: int = PARALLAX_STEPS, size: int | None = None, every: int = 1,
                spread: np.ndarray | None = None, march_steps: int = MARCH_STEPS
                ) -> np.ndarray:
    """(content, content, 4): the impostor seen from `direction` (unit, cloud → viewer).

    `atlas` is (H, W, 4) float as stored (blending is linear in whatever it holds: use the
    EXR, or decoded PNG values, for physically meaningful blends). `cloud`: which cloud of a
    packed manifest (see cloud_section). `depth`: the depth atlas as read from depth.exr,
    (H, W) or (H, W, 1) radii: each frame is then reprojected into the view through it
    (atlas/parallax.py, `steps` fixed-point steps) in the view's own basis, sampled at
    `size` × `size` pixel centres (default: the frames' content), as an engine samples the
    frames per screen pixel; without it, the frames are blended as they are. `every` > 1:
    only every `every`-th pixel of each row and column of that image (a lattice of the same
    pixels: what a measurement samples, reconstruction.py). `spread`, with `depth`: the
    spread atlas as read from spread.exr, (H, W) or (H, W, 1) radii: each frame is then
    marched as a volume, its texels' material spread along their depth
    (parallax.marched, `march_steps` steps), instead of the fixed point.
    """
    rects = frame_rects(manifest, cloud)
    atlas = np.asarray(atlas)
    if depth is None:
        return blend_view(manifest, direction,
                          lambda rc: frame_image(atlas, rects[rc])[::every, ::every],
                          cloud).astype(np.float32)
    depth = np.asarray(depth)
    depth = depth[..., 0] if depth.ndim == 3 else depth
    if depth.shape[:2] != atlas.shape[:2]:
        raise ValueError(f"the depth atlas is {depth.shape[1]}×{depth.shape[0]}, the colour "
                         f"atlas {atlas.shape[1]}×{atlas.shape[0]}: they must be tiled alike")
    records = {(r["row"], r["col"]): r for r in cloud_section(manifest, cloud)["frames"]}
    view = target_basis(np.asarray(direction, dtype=np.float64))
    size = size or next(iter(rects.values()))[2]
    if spread is not None:
        spread = spread_like(depth, spread)

        def volume(rc: tuple[int, int]) -> np.ndarray:
            return marched(frame_image(atlas, rects[rc]), frame_image(depth, rects[rc]),
                           frame_image(spread, rects[rc]), view, _frame_basis(records[rc]),
                           size, march_steps, every)
        return blend_view(manifest, direction, volume, cloud).astype(np.float32)

    def seen(rc: tuple[int, int]) -> np.ndarray:
        return reprojected(frame_image(atlas, rects[rc]), frame_image(depth, rects[rc]), view,
                           _frame_basis(records[rc]), size, steps, every)
    return blend_view(manifest, direction, seen, cloud).astype(np.float32)


def frame_bases(manifest: dict, cloud: str | None = None) -> dict[tuple[int, int], np.ndarray]:
    """(row, col) → (3, 3) rows right, up, direction of each frame, from its recorded
    direction and up (views/camera.view_basis)."""
    return {(r["row"], r["col"]): _frame_basis(r) for r in cloud_section(manifest, cloud)["frames"]}


def _frame_basis(record: dict) -> np.ndarray:
    return view_basis(np.asarray(record["direction"], dtype=np.float64),
                      np.asarray(record["up"], dtype=np.float64))


def blend_view(manifest: dict, direction: np.ndarray,
               frame_of: Callable[[tuple[int, int]], np.ndarray],
               cloud: str | None = None) -> np.ndarray:
    """Σ weight · frame_of((row, col)) over the frames the runtime blends for `direction`
    (unit, cloud → viewer), in float64: reconstruct's blend of any per-frame image."""
    layout = layout_from_manifest(manifest, cloud)
    nodes, weights = layout.blend_frames(np.asarray(direction, dtype=np.float64).reshape(1, 3))
    image = None
    for (col, row), weight in zip(nodes[0], weights[0], strict=True):
        if weight == 0.0:
            continue
        term = weight * frame_of((int(row), int(col)))
        image = term.astype(np.float64) if image is None else image + term
    return image
