"""Reading clouds and lights from a USD stage into a baked-space Scene (issue 3, "Reading").

Time: with `time` given, every attribute is read at that time code. Without it, attributes are
read at USD's default time code, unless one of the attributes read (points, widths, the
primvars, the xform ops of a cloud or light and its ancestors, light colour/intensity/exposure)
has time samples and no default value: then the whole stage is read at the earliest first time
sample among those attributes, and Scene.time and Scene.notes say so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from os import PathLike

import numpy as np
from pxr import Sdf, Tf, Usd, UsdGeom, UsdLux

from cloudbake.errors import CloudbakeError
from cloudbake.scene import DEFAULT_ALBEDO, Cloud, Scene, default_sun
from cloudbake.usd.describe import describe
from cloudbake.usd.lights import read_lights
from cloudbake.usd.names import unique_names
from cloudbake.usd.primvars import POINT_PRIMVARS, first_bad, read_point_primvar, read_widths
from cloudbake.usd.space import to_baked
from cloudbake.usd.stage import open_stage, stage_axes, tf_message

__all__ = ["StageScene", "describe", "read_stage"]

#: Singular values of a cloud's world matrix further apart than this (relative) get a note:
#: radii then use the geometric-mean scale, so puffs stay spheres.
NONUNIFORM_SCALE_RTOL = 1e-6

_PREDICATE = Usd.TraverseInstanceProxies(Usd.PrimAllPrimsPredicate)


@dataclass
class StageScene(Scene):
    """A Scene read from a stage, plus which primvars each cloud's arrays came from."""

    primvars_used: dict[str, list[str]] = field(default_factory=dict)  #: cloud path → names


def read_stage(
    path: str | PathLike,
    prims: list[str] | None = None,
    time: float | None = None,
    default_radius: float = 0.5,
    default_albedo: float = DEFAULT_ALBEDO,
    skip_invalid: bool = False,
) -> StageScene:
    """Every renderable Points prim under `prims` (default: all) and every DistantLight.

    `default_radius` is in metres (baked space) and used where a prim has no widths;
    `default_albedo` where it has no cloudbake:albedo (scene.primvars_used says which had).
    Raises CloudbakeError naming the file, the prim and the first bad index; with
    `skip_invalid` a bad Points prim is listed in `skipped` with the reason instead.
    """
    file = str(path)
    if not (math.isfinite(default_radius) and default_radius > 0.0):
        raise CloudbakeError(f"default radius {default_radius} must be > 0", file=file)
    stage = open_stage(file)
    try:
        return _read(stage, file, prims or [], time, default_radius, default_albedo,
                     skip_invalid)
    except Tf.ErrorException as error:
        raise CloudbakeError(tf_message(error), file=file) from None


def _read(
    stage: Usd.Stage, file: str, selection: list[str], time: float | None, default_radius: float,
    default_albedo: float,
    skip_invalid: bool = False,
) -> StageScene:
    up_axis, meters_per_unit, notes = stage_axes(stage, file)
    roots = _selected_roots(stage, file, selection)
    candidates, light_prims, skipped = _collect(stage, roots, file)
    code, scene_time, time_note = _resolve_time(time, candidates + light_prims, file)
    notes += [time_note] if time_note else []
    clouds_prims = []
    for prim in candidates:
        why = _hidden(prim, code)
        if why:
            skipped.append((str(prim.GetPath()), why))
        else:
            clouds_prims.append(prim)
    for prim in list(light_prims):
        if _hidden(prim, code):
            skipped.append((str(prim.GetPath()), "DistantLight: invisible"))
            light_prims.remove(prim)
    if not clouds_prims:
        raise CloudbakeError(_no_clouds_message(selection, skipped), file=file)
    cache = UsdGeom.XformCache(code)
    names = unique_names([prim.GetName() for prim in clouds_prims], fallback="cloud")
    clouds, used = [], {}
    for name, prim in zip(names, clouds_prims, strict=True):
        try:
            cloud, primvars, cloud_notes = _read_cloud(
                name, prim, cache, code, up_axis, meters_per_unit, default_radius, file
            )
        except CloudbakeError as error:
            if not skip_invalid:
                raise _with_hint(error, len(clouds_prims)) from None
            skipped.append((str(prim.GetPath()), error.message))
            continue
        if "cloudbake:albedo" not in primvars:
            cloud.albedo[:] = default_albedo
        clouds.append(cloud)
        used[cloud.path] = primvars
        notes += cloud_notes
    if not clouds:
        raise CloudbakeError(_no_clouds_message(selection, skipped), file=file)
    lights, light_notes = read_lights(light_prims, cache, code, up_axis, file)
    notes += light_notes
    default_light = not lights
    if default_light:
        lights = [default_sun()]
        notes.append("no UsdLux.DistantLight in the stage: the default sun is used")
    return StageScene(
        source=file,
        clouds=clouds,
        lights=lights,
        up_axis=up_axis,
        meters_per_unit=meters_per_unit,
        time=scene_time,
        default_light=default_light,
        skipped=skipped,
        notes=notes,
        primvars_used=used,
    )


def _with_hint(error: CloudbakeError, candidates: int) -> CloudbakeError:
    """A bad cloud among good ones: say how to bake the others."""
    if candidates < 2:
        return error
    return CloudbakeError(f"{error.message}; the other clouds are fine: --prim PATH bakes "
                          "only those named, --skip-invalid bakes all but the bad ones",
                          file=error.file, prim=error.prim)


def _selected_roots(stage: Usd.Stage, file: str, selection: list[str]) -> list[Sdf.Path]:
    """The prim paths to search under, each checked to exist."""
    if not selection:
        return [Sdf.Path.absoluteRootPath]
    roots = []
    for text in selection:
        if not (Sdf.Path.IsValidPathString(text) and _is_absolute_prim(Sdf.Path(text))):
            raise CloudbakeError(
                "is not an absolute prim path (e.g. /World/cloud)", file=file, prim=text
            )
        root = Sdf.Path(text)
        if not stage.GetPrimAtPath(root):
            raise CloudbakeError("no prim at this path in the stage", file=file, prim=text)
        roots.append(root)
    return roots


def _is_absolute_prim(path: Sdf.Path) -> bool:
    return path.IsAbsolutePath() and path.IsAbsoluteRootOrPrimPath()


def _collect(
    stage: Usd.Stage, roots: list[Sdf.Path], file: str
) -> tuple[list[Usd.Prim], list[Usd.Prim], list[tuple[str, str]]]:
    """Points prims under the roots, DistantLights anywhere, and composition-level skips."""
    candidates, lights, skipped = [], [], []
    found_under = dict.fromkeys(roots, 0)
    for prim in Usd.PrimRange.Stage(stage, _PREDICATE):
        if prim.IsA(UsdLux.DistantLight):
            why = _unusable(prim)
            if why:
                skipped.append((str(prim.GetPath()), f"DistantLight: {why}"))
            else:
                lights.append(prim)
            continue
        if not prim.IsA(UsdGeom.Points):
            continue
        under = [root for root in roots if prim.GetPath().HasPrefix(root)]
        if not under:
            continue
        for root in under:
            found_under[root] += 1
        why = _unusable(prim)
        if why:
            skipped.append((str(prim.GetPath()), why))
        else:
            candidates.append(prim)
    for root, count in found_under.items():
        if count == 0 and root != Sdf.Path.absoluteRootPath:
            raise CloudbakeError(
                "no UsdGeom.Points prim at or under this path", file=file, prim=str(root)
            )
    return candidates, lights, skipped


def _unusable(prim: Usd.Prim) -> str:
    """Why a prim cannot be baked whatever the time ("" when it can)."""
    if not prim.IsActive():
        return "inactive"
    if prim.IsAbstract():
        return "abstract (a class, or under one)"
    if not prim.IsDefined():
        return "not defined (only 'over' opinions)"
    purpose = UsdGeom.Imageable(prim).ComputePurpose()
    if purpose in (UsdGeom.Tokens.guide, UsdGeom.Tokens.proxy):
        return f"{purpose} purpose (only default and render purpose are baked)"
    return ""


def _hidden(prim: Usd.Prim, code: Usd.TimeCode) -> str:
    """'invisible' when the prim or an ancestor is invisible at the time read."""
    visibility = UsdGeom.Imageable(prim).ComputeVisibility(code)
    return "invisible" if visibility == UsdGeom.Tokens.invisible else ""


def _no_clouds_message(selection: list[str], skipped: list[tuple[str, str]]) -> str:
    where = " under " + ", ".join(selection) if selection else ""
    message = f"no UsdGeom.Points prim to bake{where}"
    if skipped:
        message += " (skipped: " + "; ".join(f"{p}: {why}" for p, why in skipped) + ")"
    return message


def _read_attributes(prim: Usd.Prim) -> list[Usd.Attribute]:
    """The attributes reading `prim` depends on, its ancestors' xform ops included."""
    attrs = []
    if prim.IsA(UsdGeom.Points):
        points = UsdGeom.Points(prim)
        attrs += [points.GetPointsAttr(), points.GetWidthsAttr()]
        api = UsdGeom.PrimvarsAPI(prim)
        for name in ["widths"] + [spec.name for spec in POINT_PRIMVARS]:
            primvar = api.GetPrimvar(name)
            if primvar:
                attrs.append(primvar.GetAttr())
    else:
        light = UsdLux.DistantLight(prim)
        attrs += [light.GetColorAttr(), light.GetIntensityAttr(), light.GetExposureAttr()]
    node = prim
    while node and not node.IsPseudoRoot():
        xformable = UsdGeom.Xformable(node)
        if xformable:
            attrs += [op.GetAttr() for op in xformable.GetOrderedXformOps()]
            attrs.append(xformable.GetVisibilityAttr())
        node = node.GetParent()
    return attrs


def _resolve_time(
    time: float | None, prims: list[Usd.Prim], file: str
) -> tuple[Usd.TimeCode, float | None, str]:
    """The time code to read at, the Scene.time to record, and a note when it fell back."""
    if time is not None:
        if not math.isfinite(time):
            raise CloudbakeError(f"time {time} is not a finite time code", file=file)
        return Usd.TimeCode(float(time)), float(time), ""
    first_samples, sample_only = [], []
    for prim in prims:
        for attr in _read_attributes(prim):
            samples = attr.GetTimeSamples() if attr else []
            if samples:
                first_samples.append(samples[0])
                if attr.Get(Usd.TimeCode.Default()) is None:
                    sample_only.append(str(attr.GetPath()))
    if not sample_only:
        return Usd.TimeCode.Default(), None, ""
    first = float(min(first_samples))
    note = (
        f"no time given and {sample_only[0]} has only time samples: read at time {first:g}, "
        "the first time sample of the points and transforms"
    )
    return Usd.TimeCode(first), first, note


def _read_cloud(
    name: str,
    prim: Usd.Prim,
    cache: UsdGeom.XformCache,
    code: Usd.TimeCode,
    up_axis: str,
    meters_per_unit: float,
    default_radius: float,
    file: str,
) -> tuple[Cloud, list[str], list[str]]:
    """The baked-space cloud of one Points prim, the primvars it used, and notes."""
    path = str(prim.GetPath())
    points = UsdGeom.Points(prim)
    raw = points.GetPointsAttr().Get(code)
    if raw is None or len(raw) == 0:
        raise CloudbakeError("has no points (an empty Points prim)", file=file, prim=path)
    local = np.asarray(raw, dtype=np.float64).reshape(-1, 3)
    n = local.shape[0]
    bad = ~np.isfinite(local)
    if bad.any():
        i = first_bad(bad)
        raise CloudbakeError(
            f"points[{i}] = {local[i].tolist()} is not finite", file=file, prim=path
        )
    matrix = np.asarray(cache.GetLocalToWorldTransform(prim), dtype=np.float64)
    linear = matrix[:3, :3]
    scale = abs(float(np.linalg.det(linear))) ** (1.0 / 3.0) if np.isfinite(matrix).all() else 0.0
    if not (np.isfinite(scale) and scale > 0.0):
        raise CloudbakeError(
            "the world transform is degenerate (zero scale or not finite)", file=file, prim=path
        )
    notes = []
    singular = np.linalg.svd(linear, compute_uv=False)
    if singular[0] > singular[-1] * (1.0 + NONUNIFORM_SCALE_RTOL):
        notes.append(f"{path}: non-uniform scale: radii use the geometric-mean scale {scale:g}")
    # USD matrices act on row vectors: p_world = p · M[:3,:3] + M[3,:3], all in float64.
    positions = to_baked(local @ linear + matrix[3, :3], up_axis, meters_per_unit)
    if not np.isfinite(positions).all():
        i = first_bad(~np.isfinite(positions))
        raise CloudbakeError(f"points[{i}] is not finite in world space", file=file, prim=path)
    widths = read_widths(points, n, code, file)
    if widths is None:
        radii = np.full(n, default_radius)
        notes.append(f"{path}: no widths: default radius {default_radius:g} m used")
    else:
        radii = 0.5 * widths * scale * meters_per_unit
    values, used = {}, []
    for spec in POINT_PRIMVARS:
        value = read_point_primvar(points, spec, n, code, file)
        if value is not None:
            values[spec.field] = value
            used.append(spec.name)
    cloud = Cloud.from_arrays(name, positions, radii, path=path, **values)
    return cloud, used, notes
