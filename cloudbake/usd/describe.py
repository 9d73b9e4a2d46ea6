"""A JSON-able summary of a Scene for `cloudbake inspect`."""

from __future__ import annotations

import numpy as np

from cloudbake.scene import Cloud, Scene

#: Cloud fields that come from primvars, their primvar names and their values when absent.
_PRIMVAR_FIELDS = (
    ("opacity", "displayOpacity", 1.0),
    ("tint", "displayColor", 1.0),
    ("albedo", "cloudbake:albedo", 0.9),
    ("density", "cloudbake:density", 1.0),
)


def _floats(values: np.ndarray) -> list[float]:
    return [float(v) for v in np.asarray(values).reshape(-1)]


def _primvars(scene: Scene, cloud: Cloud) -> list[str]:
    """The primvars the reader used, or (for a Scene built in Python) those not at default."""
    used = getattr(scene, "primvars_used", {})
    if cloud.path in used:
        return list(used[cloud.path])
    return [
        name
        for attr, name, default in _PRIMVAR_FIELDS
        if not np.all(getattr(cloud, attr) == default)
    ]


def describe_cloud(scene: Scene, cloud: Cloud) -> dict:
    centre, radius = cloud.bounding_sphere()
    low = (cloud.positions - cloud.radii[:, None]).min(axis=0)
    high = (cloud.positions + cloud.radii[:, None]).max(axis=0)
    return {
        "name": cloud.name,
        "path": cloud.path,
        "count": len(cloud),
        "bounds": {"min": _floats(low), "max": _floats(high)},
        "bounding_sphere": {"centre": _floats(centre), "radius": float(radius)},
        "radius": {"min": float(cloud.radii.min()), "max": float(cloud.radii.max())},
        "primvars": _primvars(scene, cloud),
    }


def describe(scene: Scene) -> dict:
    """Clouds, lights, source axes and units, time, what was skipped and why, and notes.

    Bounds and bounding spheres are in baked space (Y up, metres) and hold each particle's ball.
    """
    return {
        "source": scene.source,
        "source_up_axis": scene.up_axis,
        "source_meters_per_unit": scene.meters_per_unit,
        "baked_space": {"up_axis": "Y", "units": "m"},
        "time": "default" if scene.time is None else scene.time,
        "clouds": [describe_cloud(scene, cloud) for cloud in scene.clouds],
        "lights": [
            {
                "name": light.name,
                "path": light.path,
                "direction": _floats(light.direction),
                "color": _floats(light.color),
            }
            for light in scene.lights
        ],
        "default_light": scene.default_light,
        "skipped": [{"path": path, "why": why} for path, why in scene.skipped],
        "notes": list(scene.notes),
    }
