"""Parallax blending (spec/impostors.md, "Depth and parallax blending"): each blended frame is
reprojected into the target view through its depth map before the weights apply.

The target view v is the orthographic picture of the bounding sphere seen from v, in v's own
basis (views/camera.view_basis with frame_up(v)), as the direct render that judges it. A pixel
at (x, y) ∈ [−1, 1]² (radii) is the ray Q(t) = x·right_v + y·up_v + t·v. For a frame f
(right_f, up_f, d_f), the ray meets f's plane at depth z (Q · d_f = z) at frame coordinates

    (x_f, y_f) = A·(x, y) + b·(z − c·(x, y)) / (v · d_f),
    A = [[right_v·right_f, up_v·right_f], [right_v·up_f, up_v·up_f]],
    b = (v·right_f, v·up_f), c = (right_v·d_f, up_v·d_f).

The steps are IMP's (xraxra/IMP, Assets/IMP/Shaders/ImposterCommon.cginc): ImposterVertex's
VirtualPlaneUV intersects the view ray with the frame's plane through the centre (z = 0), and
ImposterSample reads the frame's depth there and shifts the uv by the frame-local ray times
that depth. Taken as a fixed point z_(k+1) = depth_f(x_f(z_k)) from z_0 = 0, PARALLAX_STEPS
times (IMP stops after one), as parallax occlusion mapping refines its guess; the colour is
read at x_f(z_K). Every read is bilinear on the frame's texel centres, clamped to its content
rect, so no step reads another frame. The same steps are in view/static/impostor.frag.glsl.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cloudbake.views.camera import frame_up, view_basis

#: This module's GLSL twin, the page's (cloudbake/view/static/parallax.glsl): every GL runtime
#: puts it into its shader with with_parallax_glsl.
PARALLAX_GLSL = Path(__file__).resolve().parent.parent / "view" / "static" / "parallax.glsl"


def with_parallax_glsl(source: str) -> str:
    """A GLSL `source` with parallax.glsl after its #version line, then `#line 2` (so the
    compiler's messages give the source's own line numbers)."""
    version, _, rest = source.partition("\n")
    return "\n".join([version, PARALLAX_GLSL.read_text(encoding="utf-8"), "#line 2", rest])

#: Depth reads per frame before the colour is read (z_1 … z_K).
PARALLAX_STEPS = 2
#: The smallest v · d_f used: a frame seen edge-on from v shifts to its rim, never to ∞.
MIN_COSINE = 1e-3


def pixel_grid(size: int) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of each pixel centre of a size × size view in radii, row 0 at the top."""
    centres = -1.0 + (np.arange(size) + 0.5) * (2.0 / size)
    return np.meshgrid(centres, -centres)


def target_basis(direction: np.ndarray) -> np.ndarray:
    """(3, 3) rows right, up, v of the target view (cloud → viewer `direction`)."""
    return view_basis(direction, frame_up(direction))


def frame_map(view: np.ndarray, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                            np.ndarray, float]:
    """(A, b, c, v·d_f) of the module's formula for target basis `view`, frame basis `frame`."""
    a = frame[:2] @ view[:2].T  # rows: frame right, up; columns: view right, up
    return a, frame[:2] @ view[2], view[:2] @ frame[2], max(float(frame[2] @ view[2]),
                                                            MIN_COSINE)


def bilinear(image: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """image (h, w, C) at frame coordinates (x, y) ∈ [−1, 1] (y up), bilinear on the texel
    centres, clamped to the image: (…, C), float32 for a float32 image (as a GPU's sampler
    filters the EXR's texels: 3× faster than float64, within 3e-5 of it), else float64. The
    texel positions are float64 either way."""
    h, w = image.shape[:2]
    px = np.clip((x + 1.0) * (0.5 * w) - 0.5, 0.0, w - 1.0)
    py = np.clip((1.0 - y) * (0.5 * h) - 0.5, 0.0, h - 1.0)
    x0 = np.minimum(px.astype(np.int64), max(w - 2, 0))  # px ≥ 0: the cast is the floor
    y0 = np.minimum(py.astype(np.int64), max(h - 2, 0))
    dtype = np.float32 if np.asarray(image).dtype == np.float32 else np.float64
    fx, fy = (px - x0).astype(dtype)[..., None], (py - y0).astype(dtype)[..., None]
    # Gathers from the flat texels (np.take on one axis: a few times faster than image[y, x]).
    src = np.asarray(image, dtype=dtype).reshape(h * w, -1)
    top_left = y0 * w + x0
    right, down = min(1, w - 1), (w if h > 1 else 0)
    top = _lerp(np.take(src, top_left, axis=0), np.take(src, top_left + right, axis=0), fx)
    bottom = _lerp(np.take(src, top_left + down, axis=0),
                   np.take(src, top_left + down + right, axis=0), fx)
    return _lerp(top, bottom, fy)


def _lerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """a + (b − a)·t, in place in a new array (no temporaries of the image's size)."""
    out = np.subtract(b, a)
    out *= t
    out += a
    return out


def reprojected(frame: np.ndarray, depth: np.ndarray, view: np.ndarray, basis: np.ndarray,
                size: int, steps: int = PARALLAX_STEPS, every: int = 1) -> np.ndarray:
    """(size, size, C), in bilinear's precision: `frame` (its content, (h, w, C)) seen from
    the target view `view` through its `depth` ((h, w) radii), frame basis `basis` (rows
    right, up, d_f). `every` > 1: only every `every`-th pixel of each row and column of that
    image (the same pixels, a lattice of ⌈size / every⌉²)."""
    a, b, c, cosine = frame_map(view, basis)
    x, y = (g[::every, ::every] for g in pixel_grid(size))
    planar_x = a[0, 0] * x + a[0, 1] * y  # A·(x, y): where the ray crosses the view plane
    planar_y = a[1, 0] * x + a[1, 1] * y
    height = c[0] * x + c[1] * y          # that crossing's depth along d_f
    depth = np.asarray(depth)
    depth = depth.reshape(depth.shape[0], depth.shape[1], 1)

    def at(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = (z - height) / cosine
        return planar_x + b[0] * t, planar_y + b[1] * t

    z = np.zeros_like(x)
    for _ in range(steps):
        z = bilinear(depth, *at(z))[..., 0]
    return bilinear(frame, *at(z))


# --- Volumetric parallax (--maps spread): each texel's material spread along its depth -------

#: Steps along each pixel's ray through a frame (the ray's chord of the bounding sphere).
MARCH_STEPS = 16


def erf(x: np.ndarray) -> np.ndarray:
    """Abramowitz & Stegun 7.1.26 (|error| ≤ 1.5e-7), as the GLSL twin computes it."""
    t = 1.0 / (1.0 + 0.3275911 * np.abs(x))
    poly = ((((1.061405429 * t - 1.453152027) * t + 1.421413741) * t - 0.284496736) * t
            + 0.254829592) * t
    return np.copysign(1.0 - poly * np.exp(-x * x), x)


def spread_like(depth: np.ndarray, spread: np.ndarray) -> np.ndarray:
    """The spread atlas (as read: (H, W) or (H, W, 1)) as (H, W), checked against the depth
    atlas `depth` ((H, W)); ValueError where they are not tiled alike. The two stay apart:
    `marched` joins one frame's texels, never the whole atlas's."""
    spread = np.asarray(spread)
    spread = spread[..., 0] if spread.ndim == 3 else spread
    if spread.shape != depth.shape[:2]:
        raise ValueError(f"the spread atlas is {spread.shape[1]}×{spread.shape[0]}, the depth "
                         f"atlas {depth.shape[1]}×{depth.shape[0]}: they must be tiled alike")
    return spread


def marched(frame: np.ndarray, depth: np.ndarray, spread: np.ndarray, view: np.ndarray,
            basis: np.ndarray, size: int, steps: int = MARCH_STEPS, every: int = 1
            ) -> np.ndarray:
    """(size, size, 4) float32: `frame` (its content, (h, w, 4) premultiplied) seen from the
    target view `view` as a volume, through its `depth` and `spread` maps ((h, w) or
    (h, w, 1) radii), frame basis `basis`; `every` as in `reprojected`.

    Each texel's material is its optical depth τ = −ln(1 − α) spread along d_f as a normal
    distribution of the depth map's mean and the spread map's σ (the weighted mean and
    standard deviation of its splats' depths). A pixel's ray is marched front to back in
    `steps` equal steps of depth z over its chord of the bounding sphere; a step takes the
    texel where the ray crosses its middle depth, the share of that texel's τ whose depth
    falls within the step (the normal's integral over it, through erf: exact for σ → 0; the
    first step's reaches to +∞, the last's to −∞, so the shares of one texel sum to 1), and
    the texel's straight colour, composited over what lies behind. Seen from the frame's own
    direction every step reads one texel, and the march gives that texel back. In float32,
    as the GLSL twin (one bilinear read of colour, depth and spread together per step)."""
    a, b, c, cosine = frame_map(view, basis)
    x, y = (g[::every, ::every] for g in pixel_grid(size))
    planar_x = a[0, 0] * x + a[0, 1] * y
    planar_y = a[1, 0] * x + a[1, 1] * y
    height = c[0] * x + c[1] * y
    # The chord: |x·right + y·up + t·v| ≤ 1, so t ∈ ±√(1 − x² − y²), z = height + t·cos.
    half = np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0)) * cosine
    near, far = np.minimum(height + half, 1.0), np.maximum(height - half, -1.0)
    step = np.maximum(near - far, 0.0) / steps
    h, w = np.shape(frame)[:2]
    texels = np.concatenate([np.asarray(frame, dtype=np.float32),
                             np.reshape(depth, (h, w, 1)).astype(np.float32),
                             np.reshape(spread, (h, w, 1)).astype(np.float32)], axis=-1)
    f32 = np.float32
    transmittance = np.ones(x.shape, dtype=f32)
    colour = np.zeros(x.shape + (3,), dtype=f32)
    half_step = (0.5 * step).astype(f32)
    root2 = f32(np.sqrt(2.0))
    for k in range(steps):
        z = near - (k + 0.5) * step
        t = (z - height) / cosine
        read = bilinear(texels, planar_x + b[0] * t, planar_y + b[1] * t)
        offset = z.astype(f32) - read[..., 4]  # the step's middle depth from the texel's mean
        scale = root2 * np.maximum(read[..., 5], f32(1e-6))
        upper = 1.0 if k == 0 else erf((offset + half_step) / scale)
        lower = -1.0 if k == steps - 1 else erf((offset - half_step) / scale)
        share = f32(0.5) * (upper - lower)
        alpha = np.clip(read[..., 3], f32(0.0), f32(OPAQUE))
        absorbed = f32(1.0) - (f32(1.0) - alpha) ** share  # 1 − e^(−τ·share)
        weight = transmittance * absorbed / np.maximum(read[..., 3], f32(1e-6))
        colour += weight[..., None] * read[..., :3]  # T · absorbed · straight colour
        transmittance *= f32(1.0) - absorbed
    return np.concatenate([colour, (f32(1.0) - transmittance)[..., None]], axis=-1)


#: The largest alpha whose optical depth the march takes (τ ≤ 6.9): a texel stored as
#: 1.0 (8-bit 255, or a float that rounded there) is as dense as this, not infinitely.
OPAQUE = 0.999
