"""What each particle's own phase costs a fly frame (shading/eye_phase.py), in one run.

Renders the frames of a flight (`cloudbake fly`'s renderer, no files) twice per frame,
alternating: the eye pass as it is (perspective cameras: the EYE_PHASE quads, each particle's
phase in the vertex shader) and the eye pass as it was before (the same quads without
EYE_PHASE, one phase per light per draw at the camera's axis, `_frame_phases(camera.back)`).
Prints seconds per frame of each (median over the frames and repeats, every GL command
finished) and the median of the per-frame ratios (each frame drawn by both, one after the
other, in alternating order: load that drifts cancels). Timings on a shared machine are under
load: the ratio is what counts.

    .venv/bin/python benchmarks/fly_eye_phase.py [examples/flight.usda] [--frames 8]
        [--mode direct] [--size 1280x720] [--repeats 3] [--model harris]
"""

from __future__ import annotations

import argparse
import statistics
import time
from contextlib import contextmanager

from cloudbake.fly.flight import FlyOptions, flight_views
from cloudbake.fly.render import FlyRenderer
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.usd.objects import read_objects
from cloudbake.usd.read import read_stage
from cloudbake.views.camera import Camera

_DRAW, _FRAME_DRAW = EyePass.draw, EyePass._frame_draw


@contextmanager
def per_draw_phase():
    """The eye pass before per-particle phases: a perspective camera drew the plain quads
    with the per-draw phase (the camera passed on without its eye takes that path; the sort
    along `back` is the same order)."""

    def draw(self, camera, targets):
        if camera.eye is None:
            return _DRAW(self, camera, targets)
        flat = Camera(camera.view_projection, (camera.right, camera.up, camera.back))
        return _DRAW(self, flat, targets)

    def frame_draw(self, camera, viewport):
        kind, per_unit = _FRAME_DRAW(self, camera, viewport)
        return ("quads" if kind == "points" else kind), per_unit

    EyePass.draw, EyePass._frame_draw = draw, frame_draw
    try:
        yield
    finally:
        EyePass.draw, EyePass._frame_draw = _DRAW, _FRAME_DRAW


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("input", nargs="?", default="examples/flight.usda")
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("--mode", default="direct")
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--model", default="harris")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    params = ModelParams.named(args.model)
    ctx = shared_context()
    scene = read_stage(args.input)
    lits = [shade(ctx, cloud, scene.lights, params).eye_lit for cloud in scene.clouds]
    options = FlyOptions(frames=args.frames, size=(width, height), model=params)
    seconds: dict[str, list[float]] = {"per particle": [], "per draw (before)": []}
    # One renderer per variant: dynamic mode's impostors depend on the frames before.
    renderers = {name: FlyRenderer(ctx, scene.clouds, scene.lights, lits, params, width,
                                   height, options.tolerance, read_objects(args.input))
                 for name in seconds}
    try:
        _, _, views = flight_views(args.input, renderers["per particle"].bounds, options)
        for repeat in range(args.repeats):
            for index, view in enumerate(views):
                names = list(renderers)[:: 1 if (repeat + index) % 2 else -1]
                for name in names:
                    seconds[name].append(_timed(renderers[name], view, args.mode, name))
    finally:
        for renderer in renderers.values():
            renderer.release()
    print(f"{args.input}: {len(views)} frames × {args.repeats}, {width}x{height}, "
          f"--mode {args.mode}, --model {args.model}; {renderer_info(ctx).get('renderer')}")
    medians = {name: statistics.median(values) for name, values in seconds.items()}
    for name, median in medians.items():
        print(f"  {name:18s} {median * 1e3:8.2f} ms per frame (median)")
    ratios = [a / b for a, b in zip(*seconds.values(), strict=True)]
    print(f"  ratio per particle / per draw: {statistics.median(ratios):.3f} (median of "
          f"{len(ratios)} per-frame ratios; quartiles {statistics.quantiles(ratios)[0]:.3f}"
          f"–{statistics.quantiles(ratios)[2]:.3f})")


def _timed(renderer: FlyRenderer, view, mode: str, name: str) -> float:
    started = time.perf_counter()
    if name == "per particle":
        renderer.render(view, mode)
    else:
        with per_draw_phase():
            renderer.render(view, mode)
    renderer.ctx.finish()
    return time.perf_counter() - started


if __name__ == "__main__":
    main()
