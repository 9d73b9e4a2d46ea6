"""Regenerates examples/flight.usda (run from the repository root).

    python examples/make_flight.py

Three small cumulus and a sun (Y-up, metres), an animated camera (/World/Camera, 48 frames)
that flies straight through the middle cloud, and a small aircraft mesh (/World/Aircraft)
that flies north (−Z) out of the east cloud (its translate has time samples), so
`cloudbake fly examples/flight.usda` shows dynamic, screen and split impostors in one short
flight, the split ending when the aircraft leaves the cloud (after frame 26).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pxr import Gf, Usd, UsdGeom

from cloudbake.generate import cumulus_arrays, sun
from cloudbake.scene import Cloud
from cloudbake.usd.write import write_points_stage

HERE = Path(__file__).resolve().parent
#: name → (centre x, z), size across (m); the camera flies along z = 0 through "middle".
CLOUDS = {"west": ((-650.0, -250.0), 380.0), "middle": ((0.0, 0.0), 420.0),
          "east": ((700.0, -350.0), 400.0)}


def _aircraft(stage: Usd.Stage, at: tuple[float, float, float], start: int, end: int) -> None:
    """A 30 m fuselage and 26 m wings as a two-box mesh, displayColor red, flying 440 m
    north from 100 m south of `at` between time codes `start` and `end`."""
    mesh = UsdGeom.Mesh.Define(stage, "/World/Aircraft")
    points, counts, indices = [], [], []
    for (sx, sy, sz) in ((4.0, 4.0, 30.0), (26.0, 1.0, 6.0)):
        base = len(points)
        points += [Gf.Vec3f(x * sx / 2, y * sy / 2, z * sz / 2)
                   for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)]
        for face in ((0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2),
                     (1, 3, 7, 5)):
            counts.append(4)
            indices += [base + k for k in face]
    mesh.GetPointsAttr().Set(points)
    mesh.GetFaceVertexCountsAttr().Set(counts)
    mesh.GetFaceVertexIndicesAttr().Set(indices)
    mesh.GetDisplayColorAttr().Set([(0.8, 0.1, 0.1)])
    translate = mesh.AddTranslateOp()
    translate.Set(Gf.Vec3d(at[0], at[1], at[2] + 100.0), start)
    translate.Set(Gf.Vec3d(at[0], at[1], at[2] - 340.0), end)


def main() -> None:
    rng = np.random.default_rng(5)
    clouds = []
    for name, (centre, size) in CLOUDS.items():
        positions, radii = cumulus_arrays(rng, 140, size, centre)
        clouds.append(Cloud.from_arrays(name, positions, radii, path=f"/World/{name}"))
    path = HERE / "flight.usda"
    write_points_stage(path, clouds, [sun()])
    stage = Usd.Stage.Open(str(path))
    stage.SetStartTimeCode(1)
    stage.SetEndTimeCode(48)
    height = float(np.mean(clouds[1].bounding_sphere()[0][1]))
    camera = UsdGeom.Camera.Define(stage, "/World/Camera")
    translate = camera.AddTranslateOp()
    translate.Set(Gf.Vec3d(0.0, height, 1400.0), 1)
    translate.Set(Gf.Vec3d(0.0, height, -250.0), 48)
    camera.GetFocalLengthAttr().Set(18.0)
    camera.GetVerticalApertureAttr().Set(15.2908)
    camera.GetClippingRangeAttr().Set(Gf.Vec2f(1.0, 20000.0))
    east = clouds[2].bounding_sphere()[0]
    _aircraft(stage, (float(east[0]), float(east[1]), float(east[2])), 1, 48)
    stage.GetRootLayer().Save()


if __name__ == "__main__":
    main()
