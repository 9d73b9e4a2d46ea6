"""Layouts: direction ↔ grid round trips (hypothesis) and the spec's formulas at known nodes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cloudbake.errors import CloudbakeError
from cloudbake.tolerances import TOL
from cloudbake.views.layouts import make_layout
from tests.clouds import random_directions

GRID_LAYOUTS = ("hemi-octahedral", "octahedral", "latlong")

coordinate = st.floats(-1.0, 1.0, allow_nan=False)
vectors = st.tuples(coordinate, coordinate, coordinate).filter(
    lambda v: math.dist(v, (0, 0, 0)) > 1e-3
)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return math.degrees(math.atan2(np.linalg.norm(np.cross(a, b)), float(a @ b)))


@settings(max_examples=200, deadline=None)
@given(vectors, st.integers(2, 40), st.sampled_from(("amplify", "godot")))
def test_hemi_octahedral_round_trip(v, n, convention):
    layout = make_layout("hemi-octahedral", n, convention)
    d = _unit(v)
    d[1] = abs(d[1])  # the layout covers y ≥ 0
    back = layout.grid_to_direction(layout.direction_to_grid(d[None]))[0]
    # The spec clamps y ≥ 0.001 before encoding: exact above, within 0.001 rad below.
    limit = TOL.angle_deg if d[1] >= 0.001 else math.degrees(0.0011)
    assert _angle_deg(d, back) <= limit


@settings(max_examples=200, deadline=None)
@given(vectors, st.integers(2, 40), st.sampled_from(("octahedral", "latlong")))
def test_sphere_layouts_round_trip(v, n, name):
    layout = make_layout(name, n)
    d = _unit(v)
    g = layout.direction_to_grid(d[None])[0]
    assert 0 <= g[0] <= layout.cols - 1 and 0 <= g[1] <= layout.rows - 1
    assert _angle_deg(d, layout.grid_to_direction(g[None])[0]) <= TOL.angle_deg


@settings(max_examples=100, deadline=None)
@given(st.floats(0.02, 0.98), st.floats(0.02, 0.98), st.integers(3, 33))
def test_grid_round_trip_inside_octahedral_grids(fx, fy, n):
    for name in ("hemi-octahedral", "octahedral"):
        layout = make_layout(name, n)
        g = np.array([[fx * (n - 1), fy * (n - 1)]])
        back = layout.direction_to_grid(layout.grid_to_direction(g))
        assert np.allclose(back, g, atol=TOL.angle_deg * n)


@settings(max_examples=100, deadline=None)
@given(st.lists(vectors, min_size=1, max_size=12), vectors)
def test_explicit_round_trip_lands_on_the_nearest_listed_direction(listed, v):
    layout = make_layout("explicit", np.array(listed))
    d = _unit(v)
    back = layout.grid_to_direction(layout.direction_to_grid(d[None]))[0]
    nearest = min(_angle_deg(d, _unit(w)) for w in listed)
    assert _angle_deg(d, back) <= nearest + TOL.float64_far


def _amplify_hemi_encode(d: np.ndarray) -> np.ndarray:
    """Amplify Impostors' VectortoHemiOctahedron(dir.xzy) * 0.5 + 0.5, transcribed."""
    n = np.array([d[0], d[2], max(d[1], 0.001)])
    n = n / np.linalg.norm(n)
    n = n / np.abs(n).sum()
    return np.array([n[0] + n[1], n[0] - n[1]]) * 0.5 + 0.5


def test_hemi_octahedral_matches_the_amplify_shader_encoding():
    layout = make_layout("hemi-octahedral", 16)
    d = random_directions(200, seed=7)
    expected = np.array([_amplify_hemi_encode(x) for x in d]) * 15
    assert np.allclose(layout.direction_to_grid(d), expected, atol=TOL.float64)


def test_godot_convention_swaps_x_and_z():
    amplify = make_layout("hemi-octahedral", 8)
    godot = make_layout("hemi-octahedral", 8, "godot")
    assert np.allclose(godot.frame_directions(), amplify.frame_directions()[..., [2, 1, 0]])


def test_hemi_octahedral_known_nodes():
    layout = make_layout("hemi-octahedral", 3)
    dirs = layout.frame_directions()
    assert np.allclose(dirs[1, 1], [0, 1, 0])  # centre: straight above
    # Corners: p = ±1 gives o on the axes, i.e. the horizon at ±x and ±z.
    assert np.allclose(dirs[0, 0], [-1, 0, 0]) and np.allclose(dirs[2, 2], [1, 0, 0])
    assert np.allclose(dirs[0, 2], [0, 0, 1]) and np.allclose(dirs[2, 0], [0, 0, -1])
    edges = dirs[[0, 1, 1, 2], [1, 0, 2, 1]]
    assert np.allclose(edges[:, 1], 0) and np.allclose(np.abs(edges[:, [0, 2]]), math.sqrt(0.5))


def test_octahedral_known_nodes():
    dirs = make_layout("octahedral", 3).frame_directions()
    assert np.allclose(dirs[1, 1], [0, 1, 0])
    for corner in (dirs[0, 0], dirs[0, 2], dirs[2, 0], dirs[2, 2]):
        assert np.allclose(corner, [0, -1, 0])
    assert np.allclose(dirs[1, 2], [1, 0, 0]) and np.allclose(dirs[2, 1], [0, 0, 1])


def test_frame_directions_row_zero_is_the_top_row_and_units():
    for name in GRID_LAYOUTS:
        layout = make_layout(name, 6)
        dirs = layout.frame_directions()
        assert dirs.shape == (layout.rows, layout.cols, 3)
        assert np.allclose(np.linalg.norm(dirs, axis=-1), 1)
        for row, col in ((0, 0), (0, layout.cols - 1), (layout.rows - 1, 2)):
            g = np.array([[col, row]], dtype=float)
            assert np.allclose(dirs[row, col], layout.grid_to_direction(g)[0])


def test_latlong_rows_run_from_above_to_below_and_the_seam_repeats():
    layout = make_layout("latlong", 5)
    assert (layout.cols, layout.rows) == (9, 5)
    dirs = layout.frame_directions()
    assert np.allclose(dirs[0], [0, 1, 0]) and np.allclose(dirs[-1], [0, -1, 0])
    assert np.allclose(dirs[2, :, 1], 0)  # middle row on the horizon
    assert np.allclose(dirs[:, 0], dirs[:, -1])
    steps = [_angle_deg(dirs[2, c], dirs[2, c + 1]) for c in range(8)]
    assert np.allclose(steps, 45.0)


def test_explicit_grid_is_the_most_square_factor_pair():
    for count, shape in ((12, (4, 3)), (7, (7, 1)), (16, (4, 4)), (1, (1, 1))):
        dirs = np.random.default_rng(count).normal(size=(count, 3))
        layout = make_layout("explicit", dirs)
        assert (layout.cols, layout.rows) == shape
        flat = layout.frame_directions().reshape(-1, 3)
        assert np.allclose(flat, dirs / np.linalg.norm(dirs, axis=1, keepdims=True))


def test_covers_and_domain_samples():
    hemi = make_layout("hemi-octahedral", 4)
    samples = hemi.domain_samples(1000)
    assert samples.shape == (1000, 3)
    assert np.allclose(np.linalg.norm(samples, axis=1), 1)
    assert hemi.covers(samples).all() and np.any(samples[:, 1] == 0.0)
    assert not hemi.covers(np.array([[0, -0.5, 1.0]]))[0]
    assert np.array_equal(samples, hemi.domain_samples(1000))
    sphere = make_layout("octahedral", 4).domain_samples(2000)
    # Equal-area spiral: each octant holds about an eighth of the samples.
    octant = np.sum(np.all(sphere > 0, axis=1))
    assert abs(octant - 250) < 15


@settings(max_examples=100, deadline=None)
@given(vectors, st.sampled_from(GRID_LAYOUTS), st.integers(2, 20))
def test_blend_weights_are_barycentric_for_the_grid_coordinate(v, name, n):
    layout = make_layout(name, n)
    d = _unit(v)[None]
    nodes, weights = layout.blend_frames(d)
    assert np.all(weights >= -TOL.float64) and math.isclose(weights.sum(), 1.0)
    # Barycentric: the weighted nodes reproduce the grid coordinate.
    assert np.allclose(weights[0] @ nodes[0], layout.direction_to_grid(d)[0],
                       atol=TOL.float64_far)
    assert np.all(nodes >= 0) and np.all(nodes[..., 0] < layout.cols)
    assert np.all(nodes[..., 1] < layout.rows)


def test_bad_layouts_are_user_errors():
    with pytest.raises(CloudbakeError):
        make_layout("cubemap", 8)
    with pytest.raises(CloudbakeError):
        make_layout("octahedral", 8, "unity")
    with pytest.raises(CloudbakeError):
        make_layout("hemi-octahedral", 1)
    with pytest.raises(CloudbakeError):
        make_layout("explicit", np.array([[0.0, 0.0, 0.0]]))
