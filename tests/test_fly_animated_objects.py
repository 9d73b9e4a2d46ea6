"""`cloudbake fly` honours animated objects: read at each frame's time code, split and drawn
where their time samples put them; a static stage's objects are read once."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom

from cloudbake.atlas.images import read_image
from cloudbake.fly.flight import FlyOptions, fly_stage
from cloudbake.fly.render import FlyRenderer
from cloudbake.generate import sun
from cloudbake.shading.model import ModelParams
from cloudbake.usd import objects as usd_objects
from cloudbake.usd.write import write_points_stage
from tests import fly_views
from tests.clouds import cumulus_cloud

WIDTH, HEIGHT = 64, 48
DISTANCE = 300.0  #: camera to cloud centre, along +Z
FOCAL, APERTURE = 18.0, 15.2908
CUBE = 30.0  #: edge, metres
TIMES = [0.0, 4.0, 8.0]  #: the cube's translate samples: right of the box, centre, left of it
HIDDEN_AT = 4.0  #: visibility samples make the cube invisible on [4, 5)


def _stage(tmp_path, animated: bool = True):
    """A cloud, a static camera looking at it along −Z and a red cube; `animated`: the cube's
    translate crosses the cloud's box and its visibility is animated. Returns (file, lo, hi,
    the cube's x samples)."""
    cloud = cumulus_cloud(60, seed=3, size=100.0)
    lo = (cloud.positions - cloud.radii[:, None]).min(axis=0)
    hi = (cloud.positions + cloud.radii[:, None]).max(axis=0)
    centre = (lo + hi) / 2
    path = tmp_path / ("moving.usda" if animated else "still.usda")
    write_points_stage(path, [cloud], [sun()])  # Y up, metres: stage space is baked space
    stage = Usd.Stage.Open(str(path))
    camera = UsdGeom.Camera.Define(stage, "/World/Camera")
    camera.AddTranslateOp().Set(Gf.Vec3d(*(centre + [0.0, 0.0, DISTANCE])))
    camera.GetFocalLengthAttr().Set(FOCAL)
    camera.GetVerticalApertureAttr().Set(APERTURE)
    camera.GetClippingRangeAttr().Set(Gf.Vec2f(1.0, 10000.0))
    cube = UsdGeom.Cube.Define(stage, "/World/Cube")
    cube.GetSizeAttr().Set(CUBE)
    cube.GetDisplayColorAttr().Set([(1.0, 0.0, 0.0)])
    xs = [hi[0] + 70.0, centre[0], lo[0] - 70.0]
    translate = cube.AddTranslateOp()
    if animated:
        for t, x in zip(TIMES, xs, strict=True):
            translate.Set(Gf.Vec3d(x, centre[1], centre[2]), t)
        visibility = cube.GetVisibilityAttr()
        visibility.Set(UsdGeom.Tokens.inherited, 0.0)
        visibility.Set(UsdGeom.Tokens.invisible, HIDDEN_AT)
        visibility.Set(UsdGeom.Tokens.inherited, HIDDEN_AT + 1.0)
    else:
        translate.Set(Gf.Vec3d(*centre))
        camera.GetFocalLengthAttr().Set(FOCAL, 0.0)  # an animated camera: frames differ in time
        camera.GetFocalLengthAttr().Set(FOCAL * 1.1, 3.0)
    stage.GetRootLayer().Save()
    return str(path), lo, hi, xs


def _fly(path, out, mode: str = "dynamic"):
    fly_stage(path, str(out), FlyOptions(mode=mode, size=(WIDTH, HEIGHT), video=False))
    with (out / "flight.csv").open() as handle:
        return list(csv.DictReader(handle))


def _pixel(x: float, y: float, eye: np.ndarray) -> tuple[int, int]:
    """(row, column) of the world point (x, y, eye z − DISTANCE) through the test's camera
    (a pinhole looking along −Z, +Y up, fov from focal length and aperture)."""
    tan_half = APERTURE / (2.0 * FOCAL)
    x_ndc = (x - eye[0]) / DISTANCE / (tan_half * WIDTH / HEIGHT)
    y_ndc = (y - eye[1]) / DISTANCE / tan_half
    return int((1.0 - y_ndc) / 2.0 * HEIGHT), int((x_ndc + 1.0) / 2.0 * WIDTH)


def _red_object(picture: np.ndarray, row: int, column: int) -> bool:
    """The red cube's colour: its albedo has no green or blue, which sky and cloud both do."""
    r, g, b = picture[row, column, :3]
    return r > 0.1 and g == 0.0 and b == 0.0


@pytest.mark.parametrize("mode", ["dynamic", "direct", "atlas"])
def test_an_animated_cube_splits_the_cloud_exactly_while_inside_and_moves(tmp_path, mode):
    path, lo, hi, xs = _stage(tmp_path)
    rows = _fly(path, tmp_path / "out", mode)
    # A static camera: the frames follow the cube's samples, one per integer time code.
    codes = [float(r["time_code"]) for r in rows]
    assert codes == [float(t) for t in range(int(TIMES[-1]) + 1)]
    centre = (lo + hi) / 2
    for row, t in zip(rows, codes, strict=True):
        x = float(np.interp(t, TIMES, xs))  # USD interpolates a translate linearly
        margin = min(abs(x - lo[0]), abs(x - hi[0]))
        assert margin > 1.0, f"frame at t={t}: the cube's centre is {margin:.2f} m from a face"
        inside = lo[0] <= x <= hi[0]
        visible = not (HIDDEN_AT <= t < HIDDEN_AT + 1.0)  # visibility is held, not blended
        split = inside and visible and mode != "atlas"  # atlas: baked quads, never split
        assert int(row["split_impostors"]) == int(split), (t, x, lo[0], hi[0])
    if mode != "atlas":
        assert sum(int(r["split_impostors"]) for r in rows) >= 2  # the oracle splits somewhere
    eye = centre + [0.0, 0.0, DISTANCE]
    first = read_image(tmp_path / "out" / "frames" / "frame_0000.png")
    last = read_image(tmp_path / "out" / "frames" / f"frame_{len(rows) - 1:04d}.png")
    right, left = _pixel(xs[0], centre[1], eye), _pixel(xs[-1], centre[1], eye)
    assert right != left
    assert _red_object(first, *right) and not _red_object(first, *left)
    assert _red_object(last, *left) and not _red_object(last, *right)


@pytest.fixture
def reads(monkeypatch) -> list[tuple[str, float]]:
    """(prim path, time code) of every object read from USD, in order."""
    found: list[tuple[str, float]] = []
    original = usd_objects.PrimReader.read

    def counted(self, prim):
        found.append((str(prim.GetPath()), self.code.GetValue()))
        return original(self, prim)

    monkeypatch.setattr(usd_objects.PrimReader, "read", counted)
    return found


@pytest.mark.parametrize("animated", [False, True])
def test_objects_are_read_once_unless_animated(tmp_path, reads, animated):
    path, *_ = _stage(tmp_path, animated=animated)
    rows = _fly(path, tmp_path / "out")
    codes = [float(r["time_code"]) for r in rows]
    assert len(set(codes)) == len(codes) > 1  # frames at distinct times
    # Static: once, at the first frame's time code; animated: at every frame's.
    assert reads == [("/World/Cube", t) for t in (codes if animated else codes[:1])]


def test_a_generated_path_reads_frame_i_at_time_code_i(tmp_path, reads):
    path, *_ = _stage(tmp_path)
    stage = Usd.Stage.Open(path)
    stage.RemovePrim("/World/Camera")
    stage.GetRootLayer().Save()
    fly_stage(path, str(tmp_path / "out"), FlyOptions(frames=3, size=(WIDTH, HEIGHT),
                                                      video=False))
    assert reads == [("/World/Cube", t) for t in (0.0, 1.0, 2.0)]


def test_a_single_time_sample_is_static_and_read_at_the_frame(tmp_path):
    path, *_ = _stage(tmp_path, animated=False)
    stage = Usd.Stage.Open(path)
    translate = UsdGeom.Xformable(stage.GetPrimAtPath("/World/Cube")).GetOrderedXformOps()[0]
    translate.GetAttr().Clear()
    translate.Set(Gf.Vec3d(7.0, 8.0, 9.0), 3.0)  # one sample: the same value at every time
    stage.GetRootLayer().Save()
    track = usd_objects.ObjectTrack(path)
    assert not track.animated and track.times == []
    (cube,) = track.at(1.0)
    assert np.allclose(cube.position, [7.0, 8.0, 9.0])  # not the default time code's origin


def test_a_hidden_frame_keeps_the_object_and_its_place(tmp_path):
    path, *_ = _stage(tmp_path)
    track = usd_objects.ObjectTrack(path)
    assert track.animated and track.times == sorted({*TIMES, HIDDEN_AT, HIDDEN_AT + 1.0})
    shown, hidden = track.at(HIDDEN_AT - 1.0), track.at(HIDDEN_AT + 0.5)
    assert [o.path for o in shown] == [o.path for o in hidden] == ["/World/Cube"]
    assert shown[0].visible and shown[0].triangles.shape == (12, 3, 3)
    assert not hidden[0].visible and hidden[0].triangles.shape == (0, 3, 3)
    assert math.isnan(hidden[0].position[0])


def _mesh_stage(tmp_path) -> str:
    """A Mesh at z = −100 whose points and faces have time samples: one square (t = 0), a
    second square to its right (t = 1), the first one tilted (t = 2)."""
    stage = Usd.Stage.CreateNew(str(tmp_path / "mesh.usda"))
    UsdGeom.SetStageUpAxis(stage, "Y")
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    mesh = UsdGeom.Mesh.Define(stage, "/World/Wing")
    mesh.GetDisplayColorAttr().Set([(1.0, 0.0, 0.0)])

    def square(x0, tilt=0.0):
        return [Gf.Vec3f(x, y, -100.0 + tilt * (x - x0)) for x, y in
                ((x0, -10.0), (x0 + 20.0, -10.0), (x0 + 20.0, 10.0), (x0, 10.0))]

    for t, points in ((0.0, square(-30.0)), (1.0, square(-30.0) + square(10.0)),
                      (2.0, square(-30.0, tilt=1.0) + square(10.0))):
        mesh.GetPointsAttr().Set(points, t)
        mesh.GetFaceVertexCountsAttr().Set([4] * (len(points) // 4), t)
        mesh.GetFaceVertexIndicesAttr().Set(list(range(len(points))), t)
    stage.GetRootLayer().Save()
    return str(tmp_path / "mesh.usda")


def test_a_reshaped_mesh_draws_as_a_renderer_made_for_that_frame(ctx, tmp_path):
    track = usd_objects.ObjectTrack(_mesh_stage(tmp_path))
    assert track.animated and track.times == [0.0, 1.0, 2.0]

    W, H = fly_views.WIDTH, fly_views.HEIGHT  # noqa: N806

    def renderer(objects):
        return FlyRenderer(ctx, [], [sun()], [], ModelParams(), W, H, 0.125, objects)

    v, pictures = fly_views.view((0.0, 0.0, 0.0)), {}
    moved = renderer(track.at(0.0))
    try:
        for t in (0.0, 1.0, 2.0):
            moved.move_objects(track.at(t))
            moved.render(v, "direct")
            fresh = renderer(track.at(t))
            try:
                fresh.render(v, "direct")
                assert np.array_equal(moved.read(), fresh.read()), t
            finally:
                fresh.release()
            pictures[t] = moved.read()
    finally:
        moved.release()
    # The second square (x 10..30 at 100 m: right of the centre) appears at t = 1; the
    # tilted first one changes its shading at t = 2.
    tan_half = math.tan(math.radians(v.fov_y_deg) / 2.0)
    right = H // 2, int((20.0 / 100.0 / (tan_half * W / H) + 1.0) / 2.0 * W)
    left = H // 2, int((-20.0 / 100.0 / (tan_half * W / H) + 1.0) / 2.0 * W)
    assert pictures[0.0][right][3] == 0.0 and pictures[1.0][right][3] == 1.0
    assert pictures[1.0][left][3] == pictures[2.0][left][3] == 1.0
    assert not np.array_equal(pictures[1.0][left], pictures[2.0][left])
