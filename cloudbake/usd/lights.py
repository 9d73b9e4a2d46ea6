"""UsdLux.DistantLights → baked-space Lights."""

from __future__ import annotations

import numpy as np
from pxr import Usd, UsdGeom, UsdLux

from cloudbake.errors import CloudbakeError
from cloudbake.scene import Light
from cloudbake.usd.names import unique_names
from cloudbake.usd.space import direction_to_baked


def light_radiance(light: UsdLux.DistantLight, time: Usd.TimeCode) -> tuple[np.ndarray, bool]:
    """color × intensity × 2^exposure (× blackbody when enabled); True if intensity unauthored."""
    color = np.asarray(light.GetColorAttr().Get(time), dtype=np.float64)
    intensity_attr = light.GetIntensityAttr()
    unauthored = not intensity_attr.HasAuthoredValue()
    # UsdLux's fallback for a DistantLight is 50000 (lux), which would swamp the model's 0..1 light.
    intensity = 1.0 if unauthored else float(intensity_attr.Get(time))
    exposure = float(light.GetExposureAttr().Get(time))
    if light.GetEnableColorTemperatureAttr().Get(time):
        kelvin = float(light.GetColorTemperatureAttr().Get(time))
        color = color * np.asarray(UsdLux.BlackbodyTemperatureAsRgb(kelvin), dtype=np.float64)
    return color * intensity * 2.0**exposure, unauthored


def light_direction(matrix: np.ndarray) -> np.ndarray:
    """The direction a light travels: its local −Z through a row-vector world matrix."""
    return -np.asarray(matrix, dtype=np.float64)[2, :3]


def read_lights(
    prims: list[Usd.Prim], cache: UsdGeom.XformCache, time: Usd.TimeCode, up_axis: str, file: str
) -> tuple[list[Light], list[str]]:
    """Baked-space lights for the DistantLight prims (in stage order) and the notes made."""
    notes, found = [], []
    for prim in prims:
        path = str(prim.GetPath())
        direction = light_direction(cache.GetLocalToWorldTransform(prim))
        length = float(np.linalg.norm(direction))
        if not (np.isfinite(length) and length > 0.0):
            raise CloudbakeError(
                "the light's transform has no direction (zero scale or not finite)",
                file=file,
                prim=path,
            )
        radiance, unauthored = light_radiance(UsdLux.DistantLight(prim), time)
        if not np.all(np.isfinite(radiance)):
            raise CloudbakeError(
                "the light's colour × intensity is not finite", file=file, prim=path
            )
        if unauthored:
            notes.append(f"{path}: inputs:intensity not authored: 1 used")
        found.append((prim.GetName(), path, direction_to_baked(direction, up_axis), radiance))
    names = unique_names([name for name, *_ in found], fallback="light")
    lights = [
        Light(name=name, path=path, direction=direction, color=color)
        for name, (_, path, direction, color) in zip(names, found, strict=True)
    ]
    return lights, notes
