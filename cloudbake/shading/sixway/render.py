"""Every frame's six-way maps into two atlases tiled exactly like the colour atlas."""

from __future__ import annotations

import numpy as np

from cloudbake.atlas.images import downsample
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.sixway import MAPS
from cloudbake.errors import CloudbakeError
from cloudbake.gl.context import check_error, release_framebuffer
from cloudbake.gl.target import FloatTarget
from cloudbake.progress import no_progress
from cloudbake.scene import Cloud
from cloudbake.shading.frames import frame_ups
from cloudbake.shading.model import ModelParams
from cloudbake.shading.phase import phase
from cloudbake.shading.sixway.axes import axis_light_directions, sixway_basis
from cloudbake.shading.sixway.eye import SixWayEyePass
from cloudbake.shading.sixway.routes import make_route
from cloudbake.views.camera import Camera
from cloudbake.views.layouts import Layout


def render_sixway(ctx, cloud: Cloud, params: ModelParams, layout: Layout, atlas: AtlasLayout,
                  *, route: str = "fast", method: str = "exact", supersample: int = 1,
                  progress=no_progress) -> dict[str, np.ndarray]:
    """{name: (H, W, 4) float32 premultiplied, row 0 on top} for MAPS.

    positive = (from +x, +y, +z, opacity), negative = (from −x, −y, −z, 0), each value the
    frame under that unit light alone (no ambient, untinted); `method` is the light pass's.
    Rendered at `supersample`× and box-filtered down, as the colour atlas is.
    """
    k = supersample
    scaled = atlas.scaled(k)
    limit = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
    if max(scaled.width, scaled.height) > limit:
        raise CloudbakeError(f"a {scaled.width}×{scaled.height} six-way render is over this "
                             f"OpenGL's {limit} px texture limit; lower --supersample, --tile "
                             "or --frames", prim=cloud.path)
    lights = make_route(route, ctx, cloud, params, method)
    targets = [FloatTarget(ctx, scaled.width, scaled.height) for _ in MAPS]
    both = ctx.framebuffer(color_attachments=[t.texture for t in targets])
    eye = SixWayEyePass(ctx, cloud, params)
    try:
        for target in targets:
            target.clear()
        directions = layout.frame_directions()
        ups = frame_ups(layout)
        for row, col in scaled.cells():
            camera = Camera.fitted(directions[row, col], ups[row, col], np.zeros(3), eye.radius)
            travel = axis_light_directions(sixway_basis(directions[row, col], ups[row, col]))
            eye.draw_maps(camera, [(both, scaled.gl_viewport(row, col))], lights.frame(travel),
                          phase(travel @ camera.back, params))
            progress(1)
        images = [t.read_view() for t in targets]  # no flipped copies: writers take views
        check_error(ctx, f"rendering the six-way maps of {cloud.path}")
    finally:
        eye.release()
        release_framebuffer(ctx, both)
        for target in targets:
            target.release()
    if k > 1:
        images = [downsample(image, k) for image in images]
    images[1][..., 3] = 0.0  # the emissive mask: none (it blended with the opacity, as it must)
    return dict(zip(MAPS, images, strict=True))
