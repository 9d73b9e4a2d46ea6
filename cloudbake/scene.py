"""The scene as plain numpy arrays: no GL, no USD.

Baked space is Y-up and in metres (the glTF convention); readers convert into it and record
what the source used.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: A particle's single-scattering albedo where neither the stage (cloudbake:albedo) nor the
#: model says otherwise: the paper's a = 0.9. ModelParams and Cloud.from_arrays use it.
DEFAULT_ALBEDO = 0.9


@dataclass(frozen=True)
class Light:
    """A directional light (UsdLux.DistantLight) in baked space."""

    name: str  #: file-safe, unique among the scene's lights (used in primvar names)
    path: str  #: prim path in the source stage; "" for the default sun
    direction: np.ndarray  #: (3,) unit vector: the direction the light travels
    color: np.ndarray  #: (3,) linear RGB: color × intensity × 2^exposure


@dataclass
class Cloud:
    """One particle set (a UsdGeom.Points prim) in baked space."""

    name: str  #: file-safe, unique among the scene's clouds (the output folder name)
    path: str  #: prim path in the source stage
    positions: np.ndarray  #: (n, 3) float64 particle centres
    radii: np.ndarray  #: (n,) float64 radii (USD widths / 2)
    opacity: np.ndarray  #: (n,) float64 scale on the splat opacity (displayOpacity)
    tint: np.ndarray  #: (n, 3) float64 colour tint (displayColor), 1 when absent
    albedo: np.ndarray  #: (n,) float64 single-scattering albedo a
    density: np.ndarray  #: (n,) float64 scale on the extinction τ, 1 when absent

    def __len__(self) -> int:
        return int(self.positions.shape[0])

    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        """Centre and radius of a sphere holding every particle's ball (centre of the box)."""
        lo = (self.positions - self.radii[:, None]).min(axis=0)
        hi = (self.positions + self.radii[:, None]).max(axis=0)
        centre = 0.5 * (lo + hi)
        radius = float(np.max(np.linalg.norm(self.positions - centre, axis=1) + self.radii))
        return centre, radius

    @staticmethod
    def from_arrays(
        name: str,
        positions: np.ndarray,
        radii: np.ndarray,
        *,
        path: str = "",
        opacity: np.ndarray | None = None,
        tint: np.ndarray | None = None,
        albedo: np.ndarray | float = DEFAULT_ALBEDO,
        density: np.ndarray | None = None,
    ) -> Cloud:
        """A cloud from arrays, filling defaults (the form tests and generators use)."""
        p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        n = p.shape[0]
        r = np.broadcast_to(np.asarray(radii, dtype=np.float64), (n,)).copy()

        def per_point(value, default, shape):
            v = default if value is None else value
            return np.broadcast_to(np.asarray(v, dtype=np.float64), shape).copy()

        return Cloud(
            name=name,
            path=path or f"/{name}",
            positions=p,
            radii=r,
            opacity=per_point(opacity, 1.0, (n,)),
            tint=per_point(tint, 1.0, (n, 3)),
            albedo=per_point(albedo, DEFAULT_ALBEDO, (n,)),
            density=per_point(density, 1.0, (n,)),
        )


def default_sun() -> Light:
    """The sun used when a stage has no DistantLight: from high in the south-east, white."""
    d = np.array([-0.4, -0.8, -0.45])
    return Light(name="sun", path="", direction=d / np.linalg.norm(d), color=np.ones(3))


@dataclass
class Scene:
    """What a stage holds, in baked space, plus what the reader skipped or assumed."""

    source: str  #: the input file as the user named it
    clouds: list[Cloud]
    lights: list[Light]
    up_axis: str = "Y"  #: the source stage's upAxis
    meters_per_unit: float = 1.0  #: the source stage's metersPerUnit
    time: float | None = None  #: the time code read (None: default time)
    default_light: bool = False  #: True when no DistantLight was found
    skipped: list[tuple[str, str]] = field(default_factory=list)  #: (prim path, why)
    notes: list[str] = field(default_factory=list)  #: defaults the reader applied
