"""The eye pass under a perspective camera takes each particle's own phase: cos θ_kl between
the direction light l travels and the unit vector from particle k towards the eye (shading.md,
"Eye pass"); under an orthographic camera one phase per draw, at the camera's axis, as before.

The oracle is the numpy phase functions of shading/phase.py and shading/octaves.py applied by
the test to each particle's own direction, and an independent pinhole (or orthographic)
projection to find the particle's centre pixel. The particles' disks do not overlap, so that
pixel's rgb / alpha is the particle's colour C_k = ambient·tint + Σ_rows L_k,row · p_row(θ_kl)
whatever the splat kernel there (the colour is premultiplied by the kernel's opacity).
"""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.fly.layer import cloud_bounds
from cloudbake.fly.modes import facing_camera
from cloudbake.fly.view import FlyView
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_count, octave_phase
from cloudbake.tolerances import TOL
from cloudbake.views.camera import Camera

SIZE = 192
FOV = 120.0
UP = np.array([0.0, 1.0, 0.0])
#: Far from the origin, as a scene's cloud is: the eye pass works relative to its centre.
OFFSET = np.array([300.0, 1200.0, -450.0])


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _lights() -> list[Light]:
    """Two lights: one travelling along +x (from the left of a viewer looking down -z), one
    from above and behind."""
    return [Light("sun", "", _unit([1.0, -0.15, 0.1]), np.ones(3)),
            Light("fill", "", _unit([-0.3, -1.0, -0.6]), np.array([0.5, 0.6, 0.8]))]


def _particles_around(eye: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Particles 6 m from `eye` at angles across a 120° view down -z, and more behind the eye:
    the eye inside the cloud. Returns (positions, visible mask)."""
    rng = np.random.default_rng(11)
    yaw = np.radians([-50.0, -25.0, 0.0, 25.0, 50.0, -40.0, 10.0, 40.0, -10.0])
    pitch = np.radians([0.0, 20.0, -8.0, -25.0, 5.0, -35.0, 35.0, 30.0, -40.0])
    ahead = np.stack([np.sin(yaw) * np.cos(pitch), np.sin(pitch), -np.cos(yaw) * np.cos(pitch)],
                     axis=1)
    behind = _unit(rng.normal(size=(6, 3)) * [1.0, 1.0, 0.2] + [0.0, 0.0, 1.0])
    directions = np.concatenate([ahead, behind])
    visible = np.arange(len(directions)) < len(ahead)
    return eye + 6.0 * directions, visible


def _pinhole(points, eye, target, size, fov_y_deg):
    """(col, row from the top, disk radius factor focal/depth), by similar triangles."""
    back = _unit(eye - target)
    right = _unit(np.cross(UP, back))
    true_up = np.cross(back, right)
    rel = points - eye
    depth = -(rel @ back)
    focal = (size / 2) / np.tan(np.radians(fov_y_deg) / 2)
    return size / 2 + focal * (rel @ right) / depth, size / 2 - focal * (rel @ true_up) / depth, \
        focal / depth


def _centre_colours(image, col, row, disk_px, radii) -> np.ndarray:
    """(n, 3) rgb / alpha at each particle's centre pixel; the disks must not overlap."""
    for a in range(len(col)):
        for b in range(a):
            gap = np.hypot(col[a] - col[b], row[a] - row[b])
            assert gap > (disk_px[a] * radii[a] + disk_px[b] * radii[b]) + 2.0, (a, b)
    pixels = image[row.astype(int), col.astype(int)].astype(np.float64)
    assert np.all(pixels[:, 3] > 0.2), pixels[:, 3]  # the splat's centre, not its rim
    return pixels[:, :3] / pixels[:, 3:]


def _oracle(cloud, lights, lit, params, towards_eye) -> np.ndarray:
    """C_k = ambient·tint + Σ_l Σ_i L_k,(l,i) · p_i(θ_kl), θ_kl from each particle's own
    unit vector towards the eye (k, 3)."""
    k = octave_count(params)
    colour = params.ambient * cloud.tint.copy()
    for index, light in enumerate(lights):
        cos = _unit(towards_eye) @ _unit(light.direction)
        for i in range(k):
            colour += lit[index * k + i] * octave_phase(cos, params, i)[:, None]
    return colour


def _lit(rows: int, n: int) -> np.ndarray:
    return np.random.default_rng(rows * 100 + n).uniform(0.2, 1.0, (rows, n, 3))


PARAMS = {
    "rayleigh": ModelParams(),
    "isotropic": ModelParams(phase="isotropic"),
    "henyey-greenstein": ModelParams(phase="henyey-greenstein", g=0.6, ambient=0.05),
    "backward-hg": ModelParams(phase="henyey-greenstein", g=-0.35),
    "octaves": ModelParams.named("octaves"),  # HG 0.85, 3 octaves: g·cⁱ
    "octaves-rayleigh": ModelParams.named("octaves", phase="rayleigh", g=0.0),  # cⁱ blends
}


def _draw_inside(ctx, float_target, params):
    """The cloud around the eye, through a perspective camera at the eye looking down -z."""
    eye_world = OFFSET.copy()
    target_world = eye_world + [0.0, 0.0, -1.0]
    positions, visible = _particles_around(eye_world)
    radii = np.full(len(positions), 0.35)
    cloud = Cloud.from_arrays("around", positions, radii)
    lights = _lights()
    lit = _lit(len(lights) * octave_count(params), len(cloud))
    eye = EyePass(ctx, cloud, lights, lit, params)
    target = float_target(SIZE)
    camera = Camera.perspective(eye_world - eye.centre, target_world - eye.centre, UP, FOV)
    try:
        assert eye._frame_draw(camera, (0, 0, SIZE, SIZE))[0] == "perspective"
        eye.draw(camera, [(target, (0, 0, SIZE, SIZE))])
    finally:
        eye.release()
    col, row, disk = _pinhole(positions[visible], eye_world, target_world, SIZE, FOV)
    measured = _centre_colours(target.read(), col, row, disk, radii[visible])
    sub = Cloud.from_arrays("seen", positions[visible], radii[visible])
    expected = _oracle(sub, lights, lit[:, visible], params, eye_world - positions[visible])
    return measured, expected, positions[visible] - eye_world


@pytest.mark.parametrize("name", list(PARAMS))
def test_each_particle_takes_its_own_phase_with_the_eye_inside_the_cloud(ctx, float_target,
                                                                         name):
    measured, expected, _ = _draw_inside(ctx, float_target, PARAMS[name])
    np.testing.assert_allclose(measured, expected, rtol=TOL.eye_phase_rtol)


def test_particles_on_opposite_sides_of_the_eye_scatter_differently(ctx, float_target):
    # Forward-peaked HG, one light along +x: the particle 50° to the left (the light comes from
    # behind it towards the eye) is lit far more than the one 50° to the right. One phase per
    # draw, at the camera's axis (cos θ ≈ 0.1 for both), would give them the same colour.
    params = ModelParams(phase="henyey-greenstein", g=0.6, ambient=0.0)
    light = Light("sun", "", np.array([1.0, 0.0, 0.0]), np.ones(3))
    eye_world = OFFSET.copy()
    target_world = eye_world + [0.0, 0.0, -1.0]
    yaw = np.radians([-50.0, 50.0])
    positions = eye_world + 6.0 * np.stack([np.sin(yaw), [0.0, 0.0], -np.cos(yaw)], axis=1)
    cloud = Cloud.from_arrays("pair", positions, [0.35, 0.35])
    lit = np.ones((1, 2, 3))
    eye = EyePass(ctx, cloud, [light], lit, params)
    target = float_target(SIZE)
    try:
        eye.draw(Camera.perspective(eye_world - eye.centre, target_world - eye.centre, UP, FOV),
                 [(target, (0, 0, SIZE, SIZE))])
    finally:
        eye.release()
    col, row, disk = _pinhole(positions, eye_world, target_world, SIZE, FOV)
    left, right = _centre_colours(target.read(), col, row, disk, cloud.radii)[:, 0]
    # Independent of the code: HG(±sin 50°; 0.6), 4π-normalised.
    expected = [(1 - 0.36) / (1 + 0.36 - 1.2 * s) ** 1.5 for s in (np.sin(yaw[1]), -np.sin(yaw[1]))]
    np.testing.assert_allclose([left, right], expected, rtol=TOL.eye_phase_rtol)
    assert left > 5.0 * right


def test_the_fly_s_facing_camera_takes_the_phase_at_each_particle(ctx, float_target):
    # fly's direct drawing: billboards facing the eye → centre axis, the eye in the frame at the
    # cloud's centre (render.facing_camera); the eye a little outside the cloud.
    params = PARAMS["henyey-greenstein"]
    rng = np.random.default_rng(5)
    grid = np.array([[x, y, z] for x in (-4.0, 0.0, 4.0) for y in (-3.0, 3.0)
                     for z in (-2.0, 2.0)])
    positions = OFFSET + grid + rng.uniform(-0.4, 0.4, grid.shape)
    cloud = Cloud.from_arrays("box", positions, np.full(len(grid), 0.3))
    lights = _lights()
    lit = _lit(len(lights), len(cloud))
    eye_world = OFFSET + [1.0, 0.5, 9.0]
    forward = _unit(OFFSET - eye_world)
    view = FlyView(eye_world, forward, UP, 90.0, SIZE, SIZE, 0.1, 100.0)
    bounds = cloud_bounds(cloud)
    eye = EyePass(ctx, cloud, lights, lit, params)
    target = float_target(SIZE)
    try:
        eye.draw(facing_camera(view, bounds, eye.centre), [(target, (0, 0, SIZE, SIZE))])
    finally:
        eye.release()
    # Some particles lie behind others from this eye: keep those whose disks stand alone.
    col, row, disk = _pinhole(positions, eye_world, eye_world + forward, SIZE, 90.0)
    alone = [a for a in range(len(grid)) if all(
        np.hypot(col[a] - col[b], row[a] - row[b]) > (disk[a] + disk[b]) * 0.3 + 2.0
        for b in range(len(grid)) if b != a)]
    assert len(alone) >= 6, alone
    measured = _centre_colours(target.read(), col[alone], row[alone], disk[alone],
                               cloud.radii[alone])
    sub = Cloud.from_arrays("alone", positions[alone], cloud.radii[alone])
    expected = _oracle(sub, lights, lit[:, alone], params, eye_world - positions[alone])
    np.testing.assert_allclose(measured, expected, rtol=TOL.eye_phase_rtol)


def _ortho_pixels(points, centre, radius, direction, size):
    """(col, row from the top, px per unit) through the orthographic camera fitted to the
    sphere (it spans the sphere's diameter), by projection onto the image plane."""
    back = _unit(direction)
    right = _unit(np.cross(UP, back))
    true_up = np.cross(back, right)
    rel = points - centre
    scale = size / (2.0 * radius)
    return (size / 2 + (rel @ right) * scale, size / 2 - (rel @ true_up) * scale,
            np.full(len(points), scale))


@pytest.mark.parametrize("name", ["henyey-greenstein", "octaves"])
def test_an_orthographic_camera_keeps_one_phase_per_draw(ctx, float_target, name):
    # The bake's impostor frames: every particle is seen along -direction, so each light has
    # one phase, p(l_dir · direction), whatever the particle's place (the sprites' path).
    params = PARAMS[name]
    grid = np.array([[x, y, z] for x in (-3.0, 0.0, 3.0) for y in (-3.0, 0.0, 3.0)
                     for z in (0.0,)])
    positions = OFFSET + grid
    cloud = Cloud.from_arrays("flat", positions, np.full(len(grid), 0.4))
    lights = _lights()
    lit = _lit(len(lights) * octave_count(params), len(cloud))
    direction = _unit([0.2, 0.1, 1.0])
    eye = EyePass(ctx, cloud, lights, lit, params)
    target = float_target(SIZE)
    camera = Camera.fitted(direction, UP, np.zeros(3), eye.radius)
    try:
        assert eye._frame_draw(camera, (0, 0, SIZE, SIZE))[0] == "points"
        eye.render(target, (0, 0, SIZE, SIZE), direction, UP)
        centre, radius = eye.centre, eye.radius
    finally:
        eye.release()
    col, row, scale = _ortho_pixels(positions, centre, radius, direction, SIZE)
    measured = _centre_colours(target.read(), col, row, scale, cloud.radii)
    same_axis = np.broadcast_to(direction, positions.shape)
    expected = _oracle(cloud, lights, lit, params, same_axis)
    np.testing.assert_allclose(measured, expected, rtol=TOL.eye_phase_rtol)

