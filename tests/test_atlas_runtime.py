"""Reference runtime: exact at frame directions, converging as the grid grows."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.runtime import layout_from_manifest, reconstruct
from cloudbake.tolerances import TOL
from cloudbake.views.layouts import make_layout
from tests.clouds import random_directions, synthetic_manifest
from tests.convergence import ConvergenceCheck

CELL, GUTTER = 4, 1


def _smooth(d: np.ndarray) -> np.ndarray:
    """An RGBA value that varies smoothly with the view direction (the synthetic 'bake')."""
    rgb = 0.5 + 0.4 * np.sin(np.array([2.0, 3.0, 1.5]) * d[..., [0, 1, 2]] + [0.3, 1.1, -0.4])
    return np.concatenate([rgb, np.ones(d.shape[:-1] + (1,))], axis=-1)


def _synthetic_bake(layout):
    """An atlas whose frame (row, col) is filled with _smooth(its direction), and its manifest."""
    atlas = AtlasLayout(layout.cols, layout.rows, CELL, GUTTER)
    image = np.zeros((atlas.height, atlas.width, 4), dtype=np.float32)
    directions = layout.frame_directions()
    for row, col in atlas.cells():
        x, y, w, h = atlas.content_rect(row, col)
        image[y : y + h, x : x + w] = _smooth(directions[row, col])
    manifest = synthetic_manifest(layout, atlas)
    return image, manifest


def _random_views(layout, count: int, seed: int) -> np.ndarray:
    return random_directions(count, seed, upper=layout.name == "hemi-octahedral")


@pytest.mark.parametrize("name", ["hemi-octahedral", "octahedral", "latlong"])
def test_reconstruction_is_exact_at_frame_directions(name):
    layout = make_layout(name, 5)
    image, manifest = _synthetic_bake(layout)
    directions = layout.frame_directions()
    for row in range(layout.rows):
        for col in range(layout.cols):
            d = directions[row, col]
            view = reconstruct(image, manifest, d)
            assert view.shape == (CELL - 2 * GUTTER, CELL - 2 * GUTTER, 4)
            # Hemi-octahedral horizon frames: the layout's y ≥ 0.001 clamp moves them 0.06°.
            horizon = name == "hemi-octahedral" and abs(d[1]) < TOL.float64
            atol = TOL.hemi_horizon if horizon else TOL.float32
            assert np.allclose(view, _smooth(d).astype(np.float32), atol=atol)


@pytest.mark.parametrize("name", ["hemi-octahedral", "octahedral", "latlong"])
def test_reconstruction_error_falls_as_the_grid_grows(name):
    errors = {}
    for n in (4, 8, 16, 32):
        layout = make_layout(name, n)
        image, manifest = _synthetic_bake(layout)
        views = _random_views(layout, 150, seed=n)
        errors[n] = max(np.abs(reconstruct(image, manifest, d)[0, 0] - _smooth(d)).max()
                        for d in views)
    ConvergenceCheck(f"{name} reconstruction", ratio=0.25).check(errors)


def test_explicit_layout_shows_the_nearest_listed_frame():
    listed = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, 0, -1], [0, -1, 0]])
    layout = make_layout("explicit", listed.astype(float))
    image, manifest = _synthetic_bake(layout)
    assert layout_from_manifest(manifest).frame_directions().shape == (2, 3, 3)
    view = reconstruct(image, manifest, np.array([0.9, 0.3, 0.1]))
    assert np.allclose(view[0, 0], _smooth(np.array([1.0, 0.0, 0.0])))
