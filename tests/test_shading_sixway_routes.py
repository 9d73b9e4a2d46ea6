"""The six lights' transmittances: the exact route is six light passes along the axes, the fast
one gives a grid direction's own pass at that direction; both against the float64 oracle."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.reference.light_pass import light_pass_oracle
from cloudbake.shading.model import ModelParams
from cloudbake.shading.sixway.routes import FastRoute, make_route, unit_light
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud

CLOUD = cumulus_cloud(60, seed=9, size=100.0)
PARAMS = ModelParams(light_buffer=32)


def _oracle(direction: np.ndarray) -> np.ndarray:
    return light_pass_oracle(CLOUD, unit_light(direction), PARAMS)


def test_a_unit_light_is_grey_one_along_its_direction():
    light = unit_light(np.array([0.0, -3.0, 4.0]))
    np.testing.assert_allclose(light.direction, [0.0, -0.6, 0.8])
    assert light.color.tolist() == [1.0, 1.0, 1.0]


def test_the_exact_route_is_one_light_pass_per_axis(ctx):
    lights = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, 1.0], [-1.0, 0, 0], [0, 1.0, 0],
                       [0, 0, -1.0]])
    values = make_route("exact", ctx, CLOUD, PARAMS, "exact").frame(lights)
    assert values.shape == (6, 60) and values.dtype == np.float32
    for row, light in zip(values, lights, strict=True):
        np.testing.assert_allclose(row, _oracle(light), rtol=TOL.light_pass_rtol,
                                   atol=TOL.light_pass_rtol)


def test_the_fast_route_at_a_grid_direction_is_that_directions_pass(ctx):
    route = FastRoute(ctx, CLOUD, PARAMS, "exact", grid=3)
    node = route.grid.frame_directions()[1, 2]
    values = route.frame(np.array([node]))
    np.testing.assert_allclose(values[0], _oracle(node), rtol=TOL.light_pass_rtol,
                               atol=TOL.light_pass_rtol)


def test_an_unknown_route_is_the_users_error(ctx):
    with pytest.raises(CloudbakeError, match="unknown six-way method 'slow'; choose one of fast"):
        make_route("slow", ctx, CLOUD, PARAMS, "exact")
