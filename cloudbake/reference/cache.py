"""The path-traced references the speed–accuracy sweep judges radiance by: which, and where.

The standard set is a 300-particle cloud under the default sun, seen from four directions,
rendered with Mitsuba 3 (reference/pathtrace.py) by benchmarks/render_references.py and cached
as float RGBA EXRs keyed by a hash of every input (`.cache/references/` of the source checkout,
gitignored, or $CLOUDBAKE_REFERENCE_CACHE). `cached_references` reads them back and never
renders; `load_or_render` renders what is missing (the `reference` extra).
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from cloudbake.reference.density import resolution_for
from cloudbake.reference.pathtrace import path_traced_image
from cloudbake.scene import Cloud, Light, default_sun
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import frame_up

#: The source checkout's cache (gitignored), wherever the script or the sweep is run from.
DEFAULT_CACHE = Path(os.environ.get("CLOUDBAKE_REFERENCE_CACHE")
                     or Path(__file__).resolve().parents[2] / ".cache" / "references")
#: Bump when the rendering code changes in a way that changes the images.
CACHE_VERSION = 1


@dataclass(frozen=True)
class ReferenceView:
    """One reference image: a view direction (cloud → viewer) and the render settings."""

    label: str
    direction: tuple[float, float, float]
    size: int = 64
    spp: int = 2048
    phase: str = "hg"
    g: float = 0.85
    albedo: float | None = None
    extra: dict = field(default_factory=dict)


def reference_cloud(particles: int = 300, seed: int = 7) -> Cloud:
    """A cumulus-like heap of puffs, ~1 km wide, flat-bottomed (deterministic for a seed)."""
    rng = np.random.default_rng(seed)
    # Puffs fill a half-ellipsoid: wide, domed on top, cut flat at the base.
    direction = rng.normal(size=(particles, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    reach = rng.uniform(0.0, 1.0, particles) ** (1.0 / 3.0)
    offsets = direction * reach[:, None] * np.array([500.0, 260.0, 380.0])
    offsets[:, 1] = np.abs(offsets[:, 1])
    radii = rng.uniform(70.0, 150.0, particles) * (1.0 - 0.4 * reach)
    return Cloud.from_arrays("reference", offsets + np.array([0.0, 1500.0, 0.0]), radii)


def reference_set() -> list[ReferenceView]:
    """The standard views for the default sun: towards it, away from it, and two sides.

    Views lit from the viewer's side see light back-scattered by a forward-peaked phase
    function (rare, heavy-tailed paths): they need 4× the samples of the back-lit view.
    """
    sun = default_sun().direction
    return [
        ReferenceView("front-lit", tuple(-sun)),  # the sun behind the viewer
        # Looking into the sun: forward scattering, bright and quick to converge.
        ReferenceView("back-lit", tuple(sun), spp=512),
        ReferenceView("side-x", (1.0, 0.0, 0.0)),
        ReferenceView("side-z", (0.0, 0.0, 1.0)),
    ]


def reference_inputs() -> tuple[Cloud, list[Light], ModelParams]:
    """The cloud, lights and model parameters every standard reference is rendered with."""
    return reference_cloud(), [default_sun()], ModelParams()


def view_options(view: ReferenceView, resolution: int) -> dict:
    """The path_traced_image options of a view (they are part of its cache key)."""
    return dict(albedo=view.albedo, phase=view.phase, g=view.g, resolution=resolution,
                **view.extra)


@dataclass(frozen=True)
class CachedReference:
    """One standard view read back from the cache."""

    view: ReferenceView
    direction: np.ndarray  #: (3,) unit, cloud → viewer
    up: np.ndarray  #: (3,) the frame's up vector
    image: np.ndarray  #: (size, size, 4) float32 premultiplied linear RGBA, row 0 at the top


def cached_references(cache_dir: str | Path = DEFAULT_CACHE
                      ) -> tuple[list[CachedReference], str | None]:
    """The standard set from the cache, never rendering: (views, None) or ([], why not)."""
    cloud, lights, params = reference_inputs()
    resolution = resolution_for(cloud)
    found = []
    for view in reference_set():
        direction = np.asarray(view.direction, float) / np.linalg.norm(view.direction)
        up = frame_up(direction)
        path = cache_path(cloud, lights, params, direction, up, view.size, view.spp,
                          cache_dir=cache_dir, **view_options(view, resolution))
        if not path.exists():
            mitsuba = _installed("mitsuba")
            why = "mitsuba is not installed" if mitsuba == "absent" else \
                f"no cached render for mitsuba {mitsuba}"
            where = "" if Path(cache_dir) == DEFAULT_CACHE else f" --cache {cache_dir}"
            return [], (f"path-traced reference '{view.label}' not in {cache_dir} ({why}): "
                        f"run PYTHONPATH=. python benchmarks/render_references.py{where} "
                        "(needs pip install cloudbake[reference])")
        try:
            image = read_rgba(path)
        except OSError as exc:
            return [], f"cached reference {path} is unreadable ({exc}): delete it and re-render"
        found.append(CachedReference(view, direction, up, image))
    return found, None


def cache_key(cloud: Cloud, lights: list[Light], params: ModelParams, direction, up, size: int,
              spp: int, **options) -> str:
    """Hex SHA-256 of every input of a render (arrays by their float64 bytes)."""
    digest = hashlib.sha256()
    for array in (cloud.positions, cloud.radii, cloud.opacity, cloud.density):
        digest.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
    for light in lights:
        digest.update(np.asarray([*light.direction, *light.color], dtype=np.float64).tobytes())
    settings = {"params": params.to_dict(), "direction": np.asarray(direction, float).tolist(),
                "up": np.asarray(up, float).tolist(), "size": size, "spp": spp,
                "options": options, "mitsuba": _installed("mitsuba"), "version": CACHE_VERSION}
    digest.update(json.dumps(settings, sort_keys=True).encode())
    return digest.hexdigest()[:24]


def cache_path(cloud: Cloud, lights: list[Light], params: ModelParams, direction, up,
               size: int, spp: int, *, cache_dir: str | Path = DEFAULT_CACHE,
               **options) -> Path:
    """Where the render of these inputs is cached (options as for load_or_render)."""
    options.setdefault("resolution", resolution_for(cloud))
    key = cache_key(cloud, lights, params, direction, up, size, spp, **options)
    return Path(cache_dir) / f"{key}.exr"


def _installed(package: str) -> str:
    """The installed version of a package, "absent" if none (no import needed)."""
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "absent"


def load_or_render(
    cloud: Cloud,
    lights: list[Light],
    params: ModelParams,
    direction,
    up,
    size: int,
    spp: int,
    *,
    cache_dir: str | Path = DEFAULT_CACHE,
    **options,
) -> np.ndarray:
    """(size, size, 4) float32 reference from the cache, rendering and storing it if absent.

    `options` go to path_traced_image (albedo, phase, g, resolution, max_depth, seed) and into
    the key; `resolution` defaults to resolution_for(cloud).
    """
    options.setdefault("resolution", resolution_for(cloud))
    path = cache_path(cloud, lights, params, direction, up, size, spp, cache_dir=cache_dir,
                      **options)
    if path.exists():
        return read_rgba(path)
    image = path_traced_image(cloud, lights, params, np.asarray(direction, float),
                             np.asarray(up, float), size, spp, **options)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(".partial.exr")
    write_rgba(partial, image)
    partial.replace(path)  # a half-written file never looks like a cached reference
    return image


def write_rgba(path: Path, image: np.ndarray, *, half: bool = False) -> None:
    """A float32 (or, with `half`, float16) RGBA EXR (zip), byte-identical for identical pixels."""
    height, width, channels = image.shape
    spec = oiio.ImageSpec(width, height, channels, oiio.HALF if half else oiio.FLOAT)
    spec.attribute("compression", "zip")
    out = oiio.ImageOutput.create(str(path))
    if out is None or not out.open(str(path), spec):
        raise OSError(f"cannot write {path}: {oiio.geterror()}")
    ok = out.write_image(np.ascontiguousarray(image, dtype=np.float32))
    out.close()
    if not ok:
        raise OSError(f"cannot write {path}: {oiio.geterror()}")


def read_rgba(path: Path) -> np.ndarray:
    """The float32 (h, w, channels) pixels of an image file."""
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise OSError(f"cannot read {path}: {oiio.geterror()}")
    pixels = inp.read_image(oiio.FLOAT)
    inp.close()
    return np.asarray(pixels, dtype=np.float32)
