"""Per-point data of a Points prim (widths and the primvars cloudbake uses), validated."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pxr import Usd, UsdGeom

from cloudbake.errors import CloudbakeError

_SCALARS = {"float", "double", "half"}
_COLORS = {"color3f", "color3d", "color3h", "float3", "double3", "half3"}


@dataclass(frozen=True)
class PointPrimvar:
    """A primvar cloudbake reads: its name, components, and the range its values must lie in."""

    name: str  #: without the `primvars:` prefix
    field: str  #: the Cloud field it fills
    components: int
    low: float
    high: float = float("inf")


#: What each primvar means: Harris & Lastra 2001, the particle splat.
POINT_PRIMVARS = (
    PointPrimvar("displayOpacity", "opacity", 1, 0.0, 1.0),
    PointPrimvar("displayColor", "tint", 3, 0.0),
    PointPrimvar("cloudbake:albedo", "albedo", 1, 0.0, 1.0),
    PointPrimvar("cloudbake:density", "density", 1, 0.0),
)


def first_bad(mask: np.ndarray) -> int:
    """Index of the first point (row) where `mask` is true anywhere."""
    rows = mask.reshape(mask.shape[0], -1).any(axis=1)
    return int(np.argmax(rows))


def per_point(values: np.ndarray, n: int, what: str, file: str, prim: str) -> np.ndarray:
    """Broadcast one value (constant) or check n values (vertex); any other count is an error."""
    count = values.shape[0]
    if count == 1:
        return np.repeat(values, n, axis=0)
    if count != n:
        raise CloudbakeError(
            f"{what} has {count} values for {n} points (expected 1 for constant or {n} for "
            "vertex interpolation)",
            file=file,
            prim=prim,
        )
    return values


def read_widths(points: UsdGeom.Points, n: int, time: Usd.TimeCode, file: str) -> np.ndarray | None:
    """Diameters (n,) in the prim's space, or None when no widths are authored."""
    prim = str(points.GetPath())
    primvar = UsdGeom.PrimvarsAPI(points).GetPrimvar("widths")
    # UsdGeomPoints: primvars:widths, when authored, wins over widths.
    if primvar and primvar.HasAuthoredValue():
        name, raw = "primvars:widths", primvar.ComputeFlattened(time)
    else:
        name, raw = "widths", points.GetWidthsAttr().Get(time)
    if raw is None or len(raw) == 0:
        return None
    widths = per_point(np.asarray(raw, dtype=np.float64).reshape(-1), n, name, file, prim)
    bad = ~(np.isfinite(widths) & (widths > 0.0))
    if bad.any():
        i = first_bad(bad)
        raise CloudbakeError(
            f"{name}[{i}] = {widths[i]:g}: widths must be finite and > 0", file=file, prim=prim
        )
    return widths


def read_point_primvar(
    points: UsdGeom.Points, spec: PointPrimvar, n: int, time: Usd.TimeCode, file: str
) -> np.ndarray | None:
    """The primvar's values per point ((n,) or (n, 3) float64), or None when not authored."""
    prim = str(points.GetPath())
    primvar = UsdGeom.PrimvarsAPI(points).GetPrimvar(spec.name)
    if not primvar or not primvar.HasAuthoredValue():
        return None
    full = f"primvars:{spec.name}"
    type_name = primvar.GetTypeName()
    allowed = _SCALARS if spec.components == 1 else _COLORS
    if str(type_name.scalarType) not in allowed:
        raise CloudbakeError(
            f"{full} has type {type_name}; expected one of "
            + ", ".join(f"{t}[]" for t in sorted(allowed)),
            file=file,
            prim=prim,
        )
    if primvar.GetElementSize() != 1:
        raise CloudbakeError(
            f"{full} has elementSize {primvar.GetElementSize()}; only 1 is supported",
            file=file,
            prim=prim,
        )
    raw = primvar.ComputeFlattened(time)
    if raw is None:
        return None
    values = np.asarray(raw, dtype=np.float64).reshape(-1, spec.components)
    values = per_point(values, n, full, file, prim)
    bad = ~(np.isfinite(values) & (values >= spec.low) & (values <= spec.high))
    if bad.any():
        i = first_bad(bad)
        raise CloudbakeError(
            f"{full}[{i}] = {values[i].tolist()}: values must be finite and in "
            f"[{spec.low:g}, {spec.high:g}]",
            file=file,
            prim=prim,
        )
    return values.reshape(n) if spec.components == 1 else values
