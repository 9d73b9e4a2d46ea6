"""Writing USD: the shade layer of per-particle colours, and stages of Points and lights.

Both write the in-memory root layer with Sdf's own writer (Layer.Export), which puts no
`doc`, time stamp or absolute path in the header (Stage.Export would add a `doc` naming the
source), so the same input gives byte-identical files.
"""

from __future__ import annotations

import re
from os import PathLike

import numpy as np
from pxr import Gf, Sdf, Tf, Usd, UsdGeom, UsdLux, Vt

from cloudbake.errors import CloudbakeError
from cloudbake.scene import Cloud, Light, Scene
from cloudbake.usd.space import direction_from_baked, from_baked

#: What USD can write, by the suffix it picks the format from (.usdz packages are read-only).
LAYER_SUFFIXES = (".usda", ".usdc", ".usd")



def check_layer_path(path: str | PathLike) -> None:
    """A path USD can write a layer to; CloudbakeError otherwise (before any work is done)."""
    if not str(path).lower().endswith(LAYER_SUFFIXES):
        raise CloudbakeError(f"a USD layer ends in {', '.join(LAYER_SUFFIXES)} (USD picks the "
                             "format by it; .usdz packages are not written)", file=str(path))


#: Cloud fields written as primvars when any value differs from the default a reader fills in.
_PRIMVARS = (
    ("opacity", "displayOpacity", Sdf.ValueTypeNames.FloatArray, 1.0),
    ("tint", "displayColor", Sdf.ValueTypeNames.Color3fArray, 1.0),
    ("albedo", "cloudbake:albedo", Sdf.ValueTypeNames.FloatArray, 0.9),
    ("density", "cloudbake:density", Sdf.ValueTypeNames.FloatArray, 1.0),
)


def _checked(values: np.ndarray, shape: tuple[int, ...], what: str) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64)
    if array.shape != shape:
        raise ValueError(f"{what}: shape {array.shape}, expected {shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{what}: values are not finite")
    return array


def _vt(values: np.ndarray) -> Vt.Vec3fArray | Vt.FloatArray:
    array = np.ascontiguousarray(values, dtype=np.float32)
    return Vt.Vec3fArray.FromNumpy(array) if array.ndim == 2 else Vt.FloatArray.FromNumpy(array)


def _set_primvar(
    prim: Usd.Prim, name: str, type_name: Sdf.ValueTypeName, values: np.ndarray, vertex: bool
) -> None:
    interpolation = UsdGeom.Tokens.vertex if vertex else UsdGeom.Tokens.constant
    primvar = UsdGeom.PrimvarsAPI(prim).CreatePrimvar(name, type_name, interpolation)
    primvar.Set(_vt(values if vertex else values[:1]))


def _export(stage: Usd.Stage, path: str | PathLike) -> None:
    try:
        written = stage.GetRootLayer().Export(str(path))
    except Tf.ErrorException as exc:  # a write that fails (a full disk) is raised as USD text
        reasons = re.findall(r": '([^']*)'", str(exc)) or [" ".join(str(exc).split())]
        raise CloudbakeError(f"cannot write the USD layer ({reasons[0]})",
                             file=str(path)) from None
    if not written:
        raise OSError(f"{path}: could not be written")


def write_shade_layer(
    path: str | PathLike,
    scene: Scene,
    lit: dict[str, np.ndarray],
    display_color: dict[str, np.ndarray],
    display_opacity: dict[str, np.ndarray],
    sublayer: str | None = None,
) -> None:
    """A layer of `over`s at each cloud's prim path carrying its per-particle colours; with
    `sublayer` (the input, relative to the layer) opening the layer alone shows the clouds.

    `lit[cloud.path]` is (n_lights, n, 3) in scene.lights order, written as
    `primvars:cloudbake:lit:<light name>`; display colour (n, 3) and opacity (n,) as
    `primvars:displayColor` and `primvars:displayOpacity`; all vertex interpolation
    (README, "Output").
    """
    stage = Usd.Stage.CreateInMemory()
    if sublayer is not None:
        stage.GetRootLayer().subLayerPaths.append(sublayer)
    for cloud in scene.clouds:
        n = len(cloud)
        per_light = _checked(lit[cloud.path], (len(scene.lights), n, 3), f"lit[{cloud.path}]")
        color = _checked(display_color[cloud.path], (n, 3), f"display_color[{cloud.path}]")
        opacity = _checked(display_opacity[cloud.path], (n,), f"display_opacity[{cloud.path}]")
        prim = stage.OverridePrim(cloud.path)
        for light, values in zip(scene.lights, per_light, strict=True):
            name = f"cloudbake:lit:{light.name}"
            _set_primvar(prim, name, Sdf.ValueTypeNames.Color3fArray, values, vertex=True)
        _set_primvar(prim, "displayColor", Sdf.ValueTypeNames.Color3fArray, color, vertex=True)
        _set_primvar(prim, "displayOpacity", Sdf.ValueTypeNames.FloatArray, opacity, vertex=True)
    _export(stage, path)


def minus_z_to(direction: np.ndarray) -> Gf.Quatf:
    """The shortest-arc rotation taking local −Z onto the unit `direction`."""
    d = np.asarray(direction, dtype=np.float64)
    cosine = -d[2]
    if cosine < -1.0 + 1e-12:
        return Gf.Quatf(0.0, Gf.Vec3f(1.0, 0.0, 0.0))  # half a turn about X: −Z → +Z
    # q = (1 + a·d, a × d) normalised, with a = (0, 0, −1): a × d = (d_y, −d_x, 0).
    q = np.array([1.0 + cosine, d[1], -d[0], 0.0])
    q /= np.linalg.norm(q)
    return Gf.Quatf(float(q[0]), Gf.Vec3f(float(q[1]), float(q[2]), float(q[3])))


def _define_parents(stage: Usd.Stage, path: Sdf.Path) -> None:
    for parent in reversed(path.GetParentPath().GetPrefixes()):
        if not stage.GetPrimAtPath(parent):
            UsdGeom.Xform.Define(stage, parent)


def _prim_path(text: str) -> Sdf.Path:
    if not (Sdf.Path.IsValidPathString(text) and Sdf.Path(text).IsPrimPath()):
        raise ValueError(f"{text!r} is not an absolute prim path")
    path = Sdf.Path(text)
    if not path.IsAbsolutePath():
        raise ValueError(f"{text!r} is not an absolute prim path")
    return path


def _write_cloud(stage: Usd.Stage, cloud: Cloud, up_axis: str, meters_per_unit: float) -> None:
    path = _prim_path(cloud.path)
    _define_parents(stage, path)
    points = UsdGeom.Points.Define(stage, path)
    positions = from_baked(cloud.positions, up_axis, meters_per_unit)
    radii = cloud.radii / meters_per_unit
    # The float64 centre goes in a double3 translate so float32 points stay precise far out.
    centre = 0.5 * (positions.min(axis=0) + positions.max(axis=0))
    points.AddTranslateOp(UsdGeom.XformOp.PrecisionDouble).Set(Gf.Vec3d(*centre.tolist()))
    local = positions - centre
    points.GetPointsAttr().Set(_vt(local))
    points.GetWidthsAttr().Set(_vt(2.0 * radii))
    points.SetWidthsInterpolation(UsdGeom.Tokens.vertex)
    low = (local - radii[:, None]).min(axis=0)
    high = (local + radii[:, None]).max(axis=0)
    points.GetExtentAttr().Set(Vt.Vec3fArray.FromNumpy(np.stack([low, high]).astype(np.float32)))
    for field, name, type_name, default in _PRIMVARS:
        values = getattr(cloud, field)
        if not np.all(values == default):
            vertex = not np.all(values == values[:1])
            _set_primvar(points.GetPrim(), name, type_name, values, vertex)


def _write_light(stage: Usd.Stage, light: Light, up_axis: str) -> None:
    path = _prim_path(light.path or f"/Lights/{light.name}")
    _define_parents(stage, path)
    prim = UsdLux.DistantLight.Define(stage, path)
    prim.AddOrientOp().Set(minus_z_to(direction_from_baked(light.direction, up_axis)))
    color = np.asarray(light.color, dtype=np.float64)
    intensity = float(color.max())
    tint = color / intensity if intensity > 0.0 else np.ones(3)
    prim.GetColorAttr().Set(Gf.Vec3f(*tint.tolist()))
    prim.GetIntensityAttr().Set(intensity)


def write_points_stage(
    path: str | PathLike,
    clouds: list[Cloud],
    lights: list[Light],
    up_axis: str = "Y",
    meters_per_unit: float = 1.0,
) -> None:
    """A stage of UsdGeom.Points (one per cloud, at cloud.path) and UsdLux.DistantLights.

    Points are relative to a double-precision translate of the cloud's box centre; widths are
    2·radii; primvars are written only where a cloud differs from the reader's defaults. A
    light's −Z is its direction (orient op); a light without a path goes under /Lights.
    """
    if up_axis not in ("Y", "Z"):
        raise ValueError(f"up_axis {up_axis!r}: Y or Z")
    if not meters_per_unit > 0.0:
        raise ValueError(f"meters_per_unit {meters_per_unit} must be > 0")
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y if up_axis == "Y" else UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, meters_per_unit)
    for cloud in clouds:
        _write_cloud(stage, cloud, up_axis, meters_per_unit)
    for light in lights:
        _write_light(stage, light, up_axis)
    roots = stage.GetPseudoRoot().GetChildren()
    if roots:
        stage.SetDefaultPrim(roots[0])
    _export(stage, path)
