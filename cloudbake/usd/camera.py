"""A UsdGeom.Camera's time samples as the runtime's views (README, "Flying through the clouds").

The camera looks along its local −Z with local +Y up (UsdGeom.Camera); its transform, focal
length and vertical aperture give the view, and the stage's up axis and units apply as for
clouds (usd/space.py).
"""

from __future__ import annotations

import math

import numpy as np
from pxr import Gf, Usd, UsdGeom

from cloudbake.errors import CloudbakeError
from cloudbake.fly.view import FlyView
from cloudbake.usd.space import direction_to_baked, to_baked
from cloudbake.usd.stage import open_stage, stage_axes


def find_camera(stage: Usd.Stage, file: str, path: str | None) -> Usd.Prim | None:
    """The prim at `path` (which must be a Camera), else the stage's first Camera, else None."""
    if path:
        prim = stage.GetPrimAtPath(path) if path.startswith("/") else Usd.Prim()
        if not prim or not prim.IsA(UsdGeom.Camera):
            raise CloudbakeError("no UsdGeom.Camera at this path (--camera takes an absolute "
                                 "prim path, e.g. /World/Camera)", file=file, prim=path)
        return prim
    for prim in stage.Traverse():
        if prim.IsA(UsdGeom.Camera):
            return prim
    return None


def frame_times(stage: Usd.Stage, prim: Usd.Prim, frames: int | None,
                also: list[float] = ()) -> list[float]:
    """`frames` time codes evenly from the first to the last sample of the camera's transform
    and lens and of `also` (the animated objects' samples), one per integer time code when
    `frames` is None; [default] when nothing is animated."""
    samples = sorted({t for attr in _animated(prim) for t in attr.GetTimeSamples()}
                     | set(also))
    if not samples:
        return [Usd.TimeCode.Default().GetValue()] * (frames or 1)
    start, end = samples[0], samples[-1]
    if frames is None:
        frames = int(math.floor(end - start)) + 1
    if frames == 1:
        return [start]
    return [float(t) for t in np.linspace(start, end, frames)]


def _animated(prim: Usd.Prim) -> list[Usd.Attribute]:
    attrs = []
    for p in _self_and_ancestors(prim):  # a parent's animated transform moves the camera
        attrs += [a for a in p.GetAttributes() if a.GetNumTimeSamples() > 0]
    return attrs


def _self_and_ancestors(prim: Usd.Prim):
    while prim and not prim.IsPseudoRoot():
        yield prim
        prim = prim.GetParent()


def camera_views(file: str, path: str | None, frames: int | None, width: int,
                 height: int, also: list[float] = ()) -> tuple[str, list[float],
                                                            list[FlyView]] | None:
    """(camera path, time codes, one FlyView per frame) of the stage's camera, or None; the
    frames span the camera's samples and `also` (frame_times)."""
    stage = open_stage(file)
    up_axis, meters_per_unit, _ = stage_axes(stage, file)
    prim = find_camera(stage, file, path)
    if prim is None:
        return None
    times = frame_times(stage, prim, frames, also)
    views = [_view_at(prim, Usd.TimeCode(t), up_axis, meters_per_unit, width, height)
             for t in times]
    return str(prim.GetPath()), times, views


def _view_at(prim: Usd.Prim, code: Usd.TimeCode, up_axis: str, meters_per_unit: float,
             width: int, height: int) -> FlyView:
    matrix = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(code)
    eye = np.array(matrix.ExtractTranslation())
    forward = np.array(matrix.TransformDir(Gf.Vec3d(0.0, 0.0, -1.0)))
    up = np.array(matrix.TransformDir(Gf.Vec3d(0.0, 1.0, 0.0)))
    camera = UsdGeom.Camera(prim)
    focal = float(camera.GetFocalLengthAttr().Get(code))
    aperture = float(camera.GetVerticalApertureAttr().Get(code))
    if not (focal > 0.0 and aperture > 0.0):
        raise CloudbakeError(f"focalLength {focal} and verticalAperture {aperture} must be > 0",
                             file=prim.GetStage().GetRootLayer().identifier,
                             prim=str(prim.GetPath()))
    near, far = camera.GetClippingRangeAttr().Get(code)
    return FlyView(eye=to_baked(eye[None], up_axis, meters_per_unit)[0],
                   forward=direction_to_baked(forward, up_axis),
                   up=direction_to_baked(up, up_axis),
                   fov_y_deg=math.degrees(2.0 * math.atan(aperture / (2.0 * focal))),
                   width=width, height=height, near=float(near) * meters_per_unit,
                   far=float(far) * meters_per_unit)
