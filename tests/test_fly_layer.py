"""fly/layer.py: a cloud's bounds by hand, the eye-pass rows every mode draws from (one per
light and octave), and which objects a cloud holds and the back-to-front order of a frame."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.fly.layer import cloud_bounds, eye_lits
from cloudbake.generate import sun
from cloudbake.scene import Cloud
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud
from tests.fly_views import box_object, two_cloud_layer, view


def test_bounds_hold_every_particle_with_its_radius():
    cloud = Cloud.from_arrays("c", np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]]),
                              np.array([1.0, 2.0]))
    b = cloud_bounds(cloud)
    assert b.box_lo.tolist() == [-1.0, -2.0, -2.0] and b.box_hi.tolist() == [12.0, 2.0, 2.0]
    reach = np.linalg.norm(cloud.positions - b.centre, axis=1) + cloud.radii
    assert np.all(reach <= b.radius * (1 + TOL.float64))


def test_eye_lits_has_a_row_per_light_and_octave(ctx):
    cloud = cumulus_cloud(120, seed=5, size=100.0)
    plain, octaves = ModelParams(), ModelParams.named("octaves")
    [rows] = eye_lits(ctx, [cloud], [sun()], plain)
    assert np.array_equal(rows, shade(ctx, cloud, [sun()], plain).lit)
    [lobes] = eye_lits(ctx, [cloud], [sun()], octaves)
    summed = shade(ctx, cloud, [sun()], octaves).lit  # (lights, n, 3): the octaves' sum
    assert lobes.shape[0] == octaves.octaves > 1
    assert np.allclose(lobes.sum(axis=0), summed[0], rtol=TOL.float32, atol=0.0)
    # The eye pass of the octaves model takes these rows, and refuses the summed ones.
    EyePass(ctx, cloud, [sun()], lobes, octaves).release()
    with pytest.raises(ValueError, match="eye_lit"):
        EyePass(ctx, cloud, [sun()], summed, octaves)


@pytest.fixture
def layer(ctx):
    made = two_cloud_layer(ctx)
    yield made
    made.release()


def test_a_cloud_holds_the_shown_objects_in_itsbox_object(layer):
    assert layer.contained(0) == [0]
    assert layer.contained(1) == []  # the object in it is hidden


def test_the_frame_runs_farthest_first_without_held_or_hidden_objects(layer):
    order = layer.painter_order(view((0.0, 0.0, 0.0)), [0, 1])
    assert order == [("cloud", 1), ("object", 1), ("cloud", 0)]
    # From beyond the far cloud, looking back, the order turns round.
    back = layer.painter_order(view((0.0, 0.0, -2000.0), (0.0, 0.0, 1.0)), [0, 1])
    assert back == [("cloud", 0), ("object", 1), ("cloud", 1)]


def test_moved_objects_change_what_a_cloud_holds(layer):
    moved = list(layer.objects)
    moved[0] = box_object("/World/inside", (0.0, 0.0, -1000.0))
    layer.move_objects(moved)
    assert layer.contained(0) == [] and layer.contained(1) == [0]
    with pytest.raises(ValueError, match="objects the renderer was made with"):
        layer.move_objects(moved[:1])


def test_only_clouds_in_the_frustum_are_visible(layer):
    assert layer.visible(view((0.0, 0.0, 0.0))) == [0, 1]
    assert layer.visible(view((0.0, 0.0, 0.0), (0.0, 0.0, 1.0))) == []  # facing away
    assert layer.visible(view((0.0, 0.0, -700.0))) == [1]  # between them, facing the far one
