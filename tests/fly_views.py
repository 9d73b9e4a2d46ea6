"""Shared builders for the fly tests: a small view, one cloud's bounds, and a layer of two
clouds on the view axis with objects in, between and hidden."""

from __future__ import annotations

import numpy as np

from cloudbake.fly.layer import CloudLayer, eye_lits
from cloudbake.fly.schedule import CloudBounds
from cloudbake.fly.view import FlyView
from cloudbake.generate import sun
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams
from cloudbake.usd.objects import SceneObject
from tests.clouds import cumulus_cloud

WIDTH, HEIGHT = 160, 90


def view(eye, forward=(0.0, 0.0, -1.0), *, fov=60.0, near=0.1, far=1e4) -> FlyView:
    return FlyView(np.asarray(eye, dtype=float), np.asarray(forward, dtype=float),
                   np.array([0.0, 1.0, 0.0]), fov, WIDTH, HEIGHT, near, far)


def bounds(centre, radius) -> CloudBounds:
    c = np.asarray(centre, dtype=float)
    half = radius / np.sqrt(3.0)  # a cube inscribed in the sphere
    return CloudBounds(c, float(radius), c - half, c + half)


def box_object(path: str, at, visible: bool = True) -> SceneObject:
    """A one-triangle object at `at` (hidden: no triangles, as usd/objects.py reads one)."""
    at = np.asarray(at, dtype=float)
    triangles = (at + np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], dtype=float)
                 if visible else np.zeros((0, 3, 3)))
    return SceneObject(path, triangles, at, np.array([1.0, 0.0, 0.0]), visible)


#: The two clouds' centres on the view axis of view((0, 0, 0)), and the objects' places.
NEAR_Z, FAR_Z = -400.0, -1000.0


def two_cloud_layer(ctx, width: int = 64, height: int = 36) -> CloudLayer:
    """Clouds "near" (index 0) and "far"; objects: inside near (shown), between the two,
    inside far (hidden) and near the eye (hidden)."""
    clouds = []
    for name, z in (("near", NEAR_Z), ("far", FAR_Z)):
        cloud = cumulus_cloud(100, seed=1, size=100.0)
        cloud.positions += np.array([0.0, 0.0, z]) - cloud.bounding_sphere()[0]
        clouds.append(Cloud(name, f"/World/{name}", cloud.positions, cloud.radii, cloud.opacity,
                            cloud.tint, cloud.albedo, cloud.density))
    params = ModelParams()
    objects = [box_object("/World/inside", (0.0, 0.0, NEAR_Z)),
               box_object("/World/between", (0.0, 0.0, (NEAR_Z + FAR_Z) / 2)),
               box_object("/World/hidden_inside", (0.0, 0.0, FAR_Z), visible=False),
               box_object("/World/hidden_near", (0.0, 0.0, -50.0), visible=False)]
    return CloudLayer(ctx, clouds, [sun()], eye_lits(ctx, clouds, [sun()], params), params,
                      width, height, objects)
