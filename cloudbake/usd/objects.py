"""Objects the runtime draws among the clouds: every UsdGeom.Gprim that is not a cloud.

A Mesh gives its triangles (faces fanned); any other Gprim (Cube, Sphere, …) is drawn as its
world bounding box. Positions are in baked space (usd/space.py); an object's position, used for
splitting, is the centre of its world bounding box (README, "Flying through the clouds").

An object is animated when USD says a value that moves, reshapes or hides it might vary over
time (`ValueMightBeTimeVarying` on its own attributes, `TransformMightBeTimeVarying` and the
visibility of its ancestors); ObjectTrack reads the animated ones at each frame's time code and
the others once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pxr import Usd, UsdGeom

from cloudbake.usd.space import to_baked
from cloudbake.usd.stage import open_stage, stage_axes

#: The 12 triangles of a box over its 8 corners (corner k has bit 0: x, bit 1: y, bit 2: z).
_BOX = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                 [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]])
_GREY = (0.6, 0.6, 0.62)


@dataclass(frozen=True)
class SceneObject:
    """An opaque object: its triangles (m, 3, 3) in baked space and its position. A hidden one
    (invisible on this frame, or with no extent) has no triangles and is neither drawn nor
    splits a cloud."""

    path: str
    triangles: np.ndarray
    position: np.ndarray
    color: np.ndarray
    visible: bool = True


class PrimReader:
    """Reads objects of one stage at one time code (the caches are per time)."""

    def __init__(self, stage: Usd.Stage, file: str):
        self.up_axis, self.meters_per_unit, _ = stage_axes(stage, file)
        self.code = Usd.TimeCode.Default()
        self.xforms = UsdGeom.XformCache(self.code)
        self.bounds = UsdGeom.BBoxCache(self.code, [UsdGeom.Tokens.default_,
                                                    UsdGeom.Tokens.render])

    def at(self, time: float | None) -> PrimReader:
        code = Usd.TimeCode.Default() if time is None else Usd.TimeCode(time)
        if code != self.code:
            self.code = code
            self.xforms.SetTime(code)
            self.bounds.SetTime(code)
        return self

    def read(self, prim: Usd.Prim) -> SceneObject | None:
        """`prim` at the reader's time; None when it is invisible or has an empty bound."""
        code = self.code
        if UsdGeom.Imageable(prim).ComputeVisibility(code) == UsdGeom.Tokens.invisible:
            return None
        world = np.array(self.xforms.GetLocalToWorldTransform(prim), dtype=np.float64)
        box = self.bounds.ComputeWorldBound(prim).ComputeAlignedRange()
        if box.IsEmpty():
            return None
        lo, hi = np.array(box.GetMin()), np.array(box.GetMax())
        triangles = _mesh_triangles(prim, world, code) if prim.IsA(UsdGeom.Mesh) else None
        if triangles is None:
            corners = np.array([[(hi if k >> a & 1 else lo)[a] for a in range(3)]
                                for k in range(8)])
            triangles = corners[_BOX]
        axes = (self.up_axis, self.meters_per_unit)
        baked = to_baked(triangles.reshape(-1, 3), *axes).reshape(-1, 3, 3)
        color = UsdGeom.Gprim(prim).GetDisplayColorAttr().Get(code)
        return SceneObject(str(prim.GetPath()), baked, to_baked(((lo + hi) / 2)[None], *axes)[0],
                           np.array(color[0] if color else _GREY, dtype=np.float64))


def object_prims(stage: Usd.Stage) -> list[Usd.Prim]:
    """Every active Gprim that is not UsdGeom.Points, in traversal order."""
    return [p for p in stage.Traverse() if p.IsA(UsdGeom.Gprim) and not p.IsA(UsdGeom.Points)]


def read_objects(file: str, time: float | None = None) -> list[SceneObject]:
    """Every visible, active Gprim that is not UsdGeom.Points, at `time` (None: default)."""
    stage = open_stage(file)
    reader = PrimReader(stage, file).at(time)
    return [o for o in map(reader.read, object_prims(stage)) if o is not None]


def varying_times(prim: Usd.Prim) -> list[float] | None:
    """The time samples of what might move, reshape or hide `prim` over time (its own
    attributes, its ancestors' transforms and visibility), or None when nothing might."""
    attrs = [a for a in prim.GetAttributes() if a.ValueMightBeTimeVarying()]
    times: set[float] = set()
    ancestor, varies = prim.GetParent(), bool(attrs)
    while ancestor and not ancestor.IsPseudoRoot():
        xformable = UsdGeom.Xformable(ancestor)
        if xformable and xformable.TransformMightBeTimeVarying():
            varies = True
            times.update(xformable.GetTimeSamples())
        visibility = UsdGeom.Imageable(ancestor).GetVisibilityAttr()
        if visibility and visibility.ValueMightBeTimeVarying():
            attrs.append(visibility)
        ancestor = ancestor.GetParent()
    for attr in attrs:
        times.update(attr.GetTimeSamples())
    return sorted(times) if varies or attrs else None


class ObjectTrack:
    """The stage's objects over a flight: the same prims, in the same order, on every frame.

    The objects that are not animated are read once, at the first time code asked for (the
    flight's first frame: a value authored as one time sample only is there, not at the default
    time code), and every frame shares them; with nothing animated that is the whole list.
    Otherwise the track also holds every animated object, read at each frame's time code
    (hidden on a frame where it is invisible or empty).
    """

    def __init__(self, file: str):
        self._stage = stage = open_stage(file)  # (its prims expire with it)
        prims = object_prims(stage)
        samples = [varying_times(p) for p in prims]
        #: the union of the animated objects' time samples (empty when none is animated)
        self.times = sorted({t for s in samples if s is not None for t in s})
        self.animated = any(s is not None for s in samples)
        self._reader = PrimReader(stage, file)
        self._todo = list(zip(prims, [s is not None for s in samples], strict=True))
        self._prims: list[Usd.Prim] = []
        self._still: list[SceneObject | None] = []  #: None where the prim is animated
        self._last: tuple[float | None, list[SceneObject]] | None = None

    def at(self, time: float | None) -> list[SceneObject]:
        """The objects at `time` (None: the default time code)."""
        if self._todo:  # the first call: read the objects that are not animated
            reader = self._reader.at(time)
            for prim, animated in self._todo:
                still = None if animated else reader.read(prim)
                if animated or still is not None:
                    self._prims.append(prim)
                    self._still.append(still)
            self._todo = []
        if not self.animated:
            return list(self._still)
        if self._last is None or self._last[0] != time:  # (the first frame: asked twice)
            reader = self._reader.at(time)
            self._last = (time, [still if still is not None else _or_hidden(reader.read(p), p)
                                 for p, still in zip(self._prims, self._still, strict=True)])
        return list(self._last[1])


def _or_hidden(found: SceneObject | None, prim: Usd.Prim) -> SceneObject:
    if found is not None:
        return found
    return SceneObject(str(prim.GetPath()), np.zeros((0, 3, 3)), np.full(3, np.nan),
                       np.array(_GREY, dtype=np.float64), visible=False)


def _mesh_triangles(prim: Usd.Prim, world: np.ndarray, code: Usd.TimeCode) -> np.ndarray | None:
    mesh = UsdGeom.Mesh(prim)
    points = mesh.GetPointsAttr().Get(code)
    counts = mesh.GetFaceVertexCountsAttr().Get(code)
    indices = mesh.GetFaceVertexIndicesAttr().Get(code)
    if not points or not counts or indices is None:
        return None
    p = np.c_[np.asarray(points, dtype=np.float64), np.ones(len(points))] @ world  # row vectors
    p = p[:, :3]
    indices = np.asarray(indices)
    triangles, start = [], 0
    for count in counts:
        face = indices[start:start + count]
        triangles += [(face[0], face[k], face[k + 1]) for k in range(1, count - 1)]
        start += count
    if not triangles:
        return None
    return p[np.array(triangles)]
