"""The dynamic impostor frame against the direct (every particle) frame, on the GL stack."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.fly.render import FlyRenderer
from cloudbake.generate import sun
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud
from tests.fly_views import view


@pytest.fixture
def renderer(ctx):
    cloud = cumulus_cloud(300, seed=2, size=100.0)
    cloud.positions += np.array([0.0, 0.0, -400.0])
    params = ModelParams()
    lit = shade(ctx, cloud, [sun()], params).lit
    made = FlyRenderer(ctx, [cloud], [sun()], [lit], params, 160, 90, 0.125)
    yield made
    made.release()


def _rms(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)))


def test_dynamic_matches_direct_and_reuses_its_texture(renderer):
    v = view((0.0, 0.0, 0.0))
    renderer.render(v, "direct")
    direct = renderer.read()
    assert direct[..., 3].max() > 0.5  # the cloud is in the picture
    first = renderer.render(v, "dynamic")
    dynamic = renderer.read()
    assert first.updates == 1 and first.texels_rendered > 0
    # The impostor is resampled once: error well under the cloud's own contrast.
    assert _rms(dynamic, direct) < 0.1 * float(np.sqrt(np.mean(direct ** 2)))
    again = renderer.render(v, "dynamic")
    assert again.updates == 0 and again.texels_rendered == 0
    assert np.array_equal(renderer.read(), dynamic)


def test_turning_moves_the_impostor_like_the_cloud(renderer):
    v = view((0.0, 0.0, 0.0), forward=(0.05, 0.0, -1.0))
    renderer.render(view((0.0, 0.0, 0.0)), "dynamic")
    stats = renderer.render(v, "dynamic")
    assert stats.updates == 0
    dynamic = renderer.read()
    renderer.render(v, "direct")
    direct = renderer.read()
    assert _rms(dynamic, direct) < 0.1 * float(np.sqrt(np.mean(direct ** 2)))


def test_inside_the_cloud_is_a_screen_impostor(renderer):
    centre = renderer.bounds[0].centre
    stats = [renderer.render(view(centre + (0.5 * i, 0, 0)), "dynamic") for i in range(3)]
    assert [s.screen_impostors for s in stats] == [1, 1, 1]
    assert [s.updates for s in stats] == [1, 1, 1]
    assert renderer.read()[..., 3].max() > 0.1


def test_passing_through_the_cloud_does_not_pop(renderer):
    """Through the cloud, 0.2 R beside its centre, 0.05 R a frame: inside (screen impostors,
    drawn at their low resolution) the picture stays near direct's, and no frame changes more
    than direct's own change does."""
    b = renderer.bounds[0]
    offset = np.array([0.0, 0.0, 0.2 * b.radius])
    eyes = [b.centre + offset + np.array([x, 0.0, 0.0])
            for x in np.linspace(-2.0 * b.radius, 2.0 * b.radius, 81)]
    previous, inside, worst = None, [], 0.0
    for eye in eyes:
        v = view(eye, forward=(1.0, 0.0, 0.0))
        renderer.render(v, "direct")
        direct = renderer.read()
        screen = renderer.render(v, "dynamic").screen_impostors
        dynamic = renderer.read()
        if screen:
            inside.append(_rms(dynamic, direct))
        if previous is not None:
            worst = max(worst, _rms(dynamic, previous[1]) - _rms(direct, previous[0]))
        previous = (direct, dynamic)
    assert len(inside) > 20  # the path does go through the cloud
    assert max(inside) < 0.01
    assert worst < 0.01


@pytest.mark.parametrize("mode", ["direct", "dynamic"])
def test_every_mode_lays_the_near_cloud_over_the_far_one(ctx, mode):
    """The painter loop, the same for every mode: the frame of two clouds on the view axis is
    the near cloud's frame alone over the far one's (premultiplied over, in numpy), which holds
    only when the far cloud is drawn first."""
    clouds = []
    for seed, z, size in ((2, -400.0, 100.0), (3, -900.0, 400.0)):
        cloud = cumulus_cloud(300, seed=seed, size=size)
        cloud.positions += np.array([0.0, 0.0, z]) - cloud.bounding_sphere()[0]
        clouds.append(cloud)
    params = ModelParams()
    lits = [shade(ctx, c, [sun()], params).lit for c in clouds]
    frames = []
    for keep in ([0, 1], [0], [1]):
        made = FlyRenderer(ctx, [clouds[k] for k in keep], [sun()], [lits[k] for k in keep],
                           params, 160, 90, 0.125)
        try:
            made.render(view((0.0, 0.0, 0.0)), mode)
            frames.append(made.read().astype(np.float64))
        finally:
            made.release()
    both, near, far = frames
    overlap = (near[..., 3] > 0.05) & (far[..., 3] > 0.05)
    assert overlap.sum() > 100  # the near cloud does cover part of the far one
    over = near + (1.0 - near[..., 3:4]) * far
    assert np.abs(both - over).max() < TOL.eye_pass_atol
    under = far + (1.0 - far[..., 3:4]) * near  # the wrong order is told apart
    assert np.abs(both - under)[overlap].max() > 100 * TOL.eye_pass_atol
