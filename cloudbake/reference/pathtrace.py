"""A path-traced reference of the voxelised cloud with Mitsuba 3 (the `reference` extra).

What is rendered (README, "Speed and accuracy"):

- the medium: `heterogeneous`, σ_t from the DensityGrid (density.py) as a `gridvolume` (trilinear,
  cell-centred, clamped), bounded by a cube with a `null` BSDF that encloses the grid box;
- albedo: one value for the whole medium, params.albedo unless `albedo` is given (per-particle
  albedo and tint are not carried into the volume);
- phase: "hg" (Henyey–Greenstein with asymmetry `g`, default 0.85, a forward-peaked fit to cloud
  droplets' Mie scattering), "isotropic", or "rayleigh";
- each Light as a `directional` emitter: direction = light.direction (the way the light
  travels), irradiance = light.color; no other light, black background;
- an `orthographic` sensor matching cloudbake's frame camera (cloudbake.views.camera): looking
  along −direction with `up`, the bounding sphere filling the square image, row 0 at the top;
  a box pixel filter, so each pixel is the mean over its own area;
- `volpath` with max_depth `max_depth` (default 256: multiple scattering to convergence; Russian
  roulette after depth 5).

The result is premultiplied RGBA in linear radiance. RGB is the film's radiance: with a black
background, that is the cloud's colour already multiplied by its coverage. Alpha is the film's
alpha channel: volpath marks a camera sample valid when its path has a real (scatter or
absorption) collision in the medium, so the per-pixel mean of that 0/1 estimate converges to
1 − transmittance of the pixel, with standard deviation √(α(1 − α)/spp) ≤ 0.5/√spp.

Scene coordinates are baked space minus the cloud's bounding-sphere centre (float64 on the CPU),
so clouds 1e5 m from the origin lose no precision in Mitsuba's float32.
"""

from __future__ import annotations

from collections.abc import Sequence
from types import ModuleType

import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.reference.density import DensityGrid, voxelize
from cloudbake.scene import Cloud, Light
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import CAMERA_MARGIN
from cloudbake.views.camera import view_basis

PHASES = ("hg", "isotropic", "rayleigh")
#: Phase-name aliases accepted from cloudbake's own model options (shading/model.py).
_PHASE_ALIASES = {"henyey-greenstein": "hg"}
#: Voxels along the cloud's longest side when the caller gives no grid.
DEFAULT_RESOLUTION = 96
VARIANT = "scalar_rgb"
MISSING_EXTRA = "install the 'reference' extra: pip install cloudbake[reference]"


def load_mitsuba() -> ModuleType:
    """Mitsuba with the scalar_rgb variant set; CloudbakeError when the extra is missing."""
    try:
        import mitsuba as mi
    except ImportError as exc:
        raise CloudbakeError(MISSING_EXTRA) from exc
    try:
        mi.set_variant(VARIANT)
    except (ImportError, AttributeError, ValueError) as exc:
        raise CloudbakeError(f"mitsuba has no '{VARIANT}' variant ({exc}); {MISSING_EXTRA}") \
            from exc
    return mi


def path_traced_image(
    cloud: Cloud,
    lights: Sequence[Light],
    params: ModelParams,
    direction: np.ndarray,
    up: np.ndarray,
    size: int,
    spp: int,
    albedo: float | None = None,
    phase: str = "hg",
    g: float = 0.85,
    *,
    grid: DensityGrid | None = None,
    resolution: int = DEFAULT_RESOLUTION,
    max_depth: int = 256,
    seed: int = 0,
) -> np.ndarray:
    """(size, size, 4) float32 premultiplied linear RGBA of the cloud, path traced (docstring)."""
    mi = load_mitsuba()
    if grid is None:
        grid = voxelize(cloud, params, resolution)
    scene = mi.load_dict(scene_dict(mi, grid, lights, params, direction, up, size, albedo,
                                    phase, g, max_depth))
    image = mi.render(scene, spp=int(spp), seed=int(seed))
    rgba = np.array(image, dtype=np.float32).reshape(size, size, -1)
    if rgba.shape[2] != 4:
        raise RuntimeError(f"expected an RGBA film, got {rgba.shape[2]} channels")
    return np.ascontiguousarray(rgba)


def scene_dict(
    mi: ModuleType,
    grid: DensityGrid,
    lights: Sequence[Light],
    params: ModelParams,
    direction: np.ndarray,
    up: np.ndarray,
    size: int,
    albedo: float | None,
    phase: str,
    g: float,
    max_depth: int,
) -> dict:
    """The Mitsuba scene description, coordinates relative to the grid's sphere centre."""
    T = mi.ScalarTransform4f
    box_lo = grid.lo - grid.centre  # float64 subtraction before anything becomes float32
    box_size = grid.hi - grid.lo
    box_mid = box_lo + 0.5 * box_size
    data = grid.sigma_t[..., None].astype(np.float32)  # [z, y, x, channel]
    medium = {
        "type": "heterogeneous",
        "albedo": float(params.albedo if albedo is None else albedo),
        "sigma_t": {
            "type": "gridvolume",
            "grid": mi.VolumeGrid(data),
            "filter_type": "trilinear",
            "to_world": T().translate(box_lo.tolist()).scale(box_size.tolist()),
        },
        "scale": 1.0,
        "phase": phase_dict(phase, g),
    }
    scene = {
        "type": "scene",
        "integrator": {"type": "volpath", "max_depth": int(max_depth)},
        "sensor": sensor_dict(mi, direction, up, grid.radius, size,
                              reach=_box_reach(box_lo, box_size)),
        "cloud": {
            "type": "cube",
            # The unit cube is [-1, 1]³: half the box's size about its middle.
            "to_world": T().translate(box_mid.tolist()).scale((0.5 * box_size).tolist()),
            "bsdf": {"type": "null"},
            "interior": medium,
        },
    }
    for i, light in enumerate(lights):
        scene[f"light_{i}"] = {
            "type": "directional",
            "direction": np.asarray(light.direction, dtype=np.float64).tolist(),
            "irradiance": {"type": "rgb",
                           "value": np.asarray(light.color, dtype=np.float64).tolist()},
        }
    return scene


def phase_dict(phase: str, g: float) -> dict:
    """Mitsuba phase function for one of PHASES (or a cloudbake alias)."""
    name = _PHASE_ALIASES.get(phase, phase)
    if name == "hg":
        if not -1.0 < g < 1.0:
            raise ValueError(f"Henyey–Greenstein g must lie in (-1, 1), got {g}")
        return {"type": "hg", "g": float(g)}
    if name in ("isotropic", "rayleigh"):
        return {"type": name}
    raise ValueError(f"unknown phase {phase!r}; expected one of {PHASES}")


def _box_reach(box_lo: np.ndarray, box_size: np.ndarray) -> float:
    """How far the box's farthest corner lies from the origin."""
    corners = box_lo + box_size * np.array(np.meshgrid([0, 1], [0, 1], [0, 1])).reshape(3, -1).T
    return float(np.linalg.norm(corners, axis=1).max())


def sensor_dict(mi: ModuleType, direction: np.ndarray, up: np.ndarray, radius: float,
                size: int, reach: float = 0.0) -> dict:
    """Orthographic sensor framing the sphere of `radius` at the origin like the frame camera.

    It sits beyond both the sphere and `reach` (the medium box's farthest corner from the
    origin): a ray that started inside the box would not know it is in the medium and would
    see through it. The image does not depend on the distance (orthographic).
    """
    basis = view_basis(direction, up)
    distance = max(radius, reach) * (1.0 + CAMERA_MARGIN)
    eye = basis[2] * distance
    look = mi.ScalarTransform4f().look_at(origin=eye.tolist(), target=[0.0, 0.0, 0.0],
                                          up=basis[1].tolist())
    return {
        "type": "orthographic",
        # The sensor images [-1, 1]² of its local x, y: scale it to the sphere's [-R, R]².
        "to_world": look @ mi.ScalarTransform4f().scale([radius, radius, 1.0]),
        "near_clip": 0.5 * radius * CAMERA_MARGIN,
        "far_clip": 2.0 * distance + radius,
        "sampler": {"type": "independent"},
        "film": {
            "type": "hdrfilm",
            "width": int(size),
            "height": int(size),
            "pixel_format": "rgba",
            "rfilter": {"type": "box"},
        },
    }
