"""A USD stage builder shared by the tests that write their own input stages (pxr only)."""

from __future__ import annotations

from pxr import Usd, UsdGeom

#: Three points of a small test cloud (stage units).
POINTS = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 2.0, 0.0)]
_AXES = {"Y": UsdGeom.Tokens.y, "Z": UsdGeom.Tokens.z}


def new_stage(path, up_axis: str | None = None, meters_per_unit: float | None = None
              ) -> Usd.Stage:
    """A new stage at `path`, authoring upAxis and metersPerUnit only where given (a stage
    that leaves them unauthored is a case of its own)."""
    stage = Usd.Stage.CreateNew(str(path))
    if up_axis is not None:
        UsdGeom.SetStageUpAxis(stage, _AXES[up_axis])
    if meters_per_unit is not None:
        UsdGeom.SetStageMetersPerUnit(stage, meters_per_unit)
    return stage


def add_points(stage: Usd.Stage, path: str, points=POINTS, widths=None) -> UsdGeom.Points:
    """A Points prim at `path` with `points` and, if given, `widths`."""
    prim = UsdGeom.Points.Define(stage, path)
    if points is not None:
        prim.GetPointsAttr().Set(points)
    if widths is not None:
        prim.GetWidthsAttr().Set(list(widths))
    return prim
