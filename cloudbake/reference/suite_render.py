"""Rendering the reference set of reference/suite.py with Mitsuba 3, and reading it back.

`render_suite` writes one half-float RGBA EXR per view and an index.json that records, per
view, its cloud, sun, direction, split, spp and seed, and once, everything else the images
depend on (model parameters, phase, albedo, max depth, Mitsuba's version and variant, each
cloud's particle count and a digest of its arrays, the command). `read_suite` reads the set
back with OpenImageIO alone: the CI tests need no Mitsuba.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cloudbake.reference.cache import _installed, read_rgba, write_rgba
from cloudbake.reference.density import resolution_for, voxelize
from cloudbake.reference.pathtrace import VARIANT, path_traced_image
from cloudbake.reference.suite import (
    EVAL_DOWNSAMPLE,
    FITTING,
    HELD_OUT,
    SIZE,
    SPP_FACTOR,
    SuiteView,
    suite_cloud,
    suite_views,
    sun_light,
)
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams

INDEX = "index.json"
#: The medium the references render (the path tracer's, not cloudbake's model's).
PHASE, G, MAX_DEPTH = "hg", 0.85, 256


def cloud_digest(cloud: Cloud) -> str:
    """Hex SHA-256 (24 digits) of a cloud's particle arrays, rounded to float32 first.

    The rounding makes the digest name the cloud rather than one machine's last bits: numpy's
    transcendental functions (the generators' powers and roots) dispatch on the processor
    (AVX-512 SVML or not) and may differ in the last bit of a float64 from one to the next.
    """
    digest = hashlib.sha256()
    for array in (cloud.positions, cloud.radii, cloud.opacity, cloud.density, cloud.albedo):
        digest.update(np.ascontiguousarray(array, dtype=np.float32).tobytes())
    return digest.hexdigest()[:24]


def render_suite(out: Path, spp: int, command: str, *, size: int = SIZE,
                 clouds: tuple[str, ...] = FITTING + HELD_OUT,
                 log: Callable[[str], None] = print) -> dict:
    """Render every view of `clouds` into `out`; returns (and writes) the index.

    If `out` already holds a set (its index.json), each view is rendered once more, at its
    first pass's spp (`spp` is then not used), with seed
    1000·(passes) + its number and averaged in (the committed image is the mean of the passes,
    its spp their sum); the view's entry records every seed and, from the first two passes,
    its noise: the relative RMS of one pass's noise at the committed and evaluation sizes.
    """
    out.mkdir(parents=True, exist_ok=True)
    if (out / INDEX).exists():
        return add_pass(out, command, log)
    params = ModelParams()
    index = {"command": command, "size": size, "spp": spp, "phase": PHASE, "g": G,
             "albedo": params.albedo, "max_depth": MAX_DEPTH, "params": params.to_dict(),
             "mitsuba": _installed("mitsuba"), "variant": VARIANT,
             "fitting": list(FITTING), "held_out": list(HELD_OUT), "clouds": {}, "views": []}
    started = time.perf_counter()
    for name in clouds:
        cloud = suite_cloud(name)
        resolution = resolution_for(cloud)
        grid = voxelize(cloud, params, resolution)
        index["clouds"][name] = {"particles": len(cloud), "digest": cloud_digest(cloud),
                                 "resolution": resolution}
        for number, view in enumerate(suite_views((name,))):
            t0 = time.perf_counter()
            light = sun_light(view.sun)
            view_spp = int(spp * SPP_FACTOR[view.view])
            image = path_traced_image(cloud, [light], params, view.direction, view.up, size,
                                      view_spp, phase=PHASE, g=G, grid=grid, max_depth=MAX_DEPTH,
                                      seed=number)
            write_rgba(out / f"{view.label}.exr", image, half=True)
            seconds = time.perf_counter() - t0
            index["views"].append({
                "file": f"{view.label}.exr", "cloud": name, "sun": view.sun, "view": view.view,
                "split": view.split, "direction": view.direction.tolist(),
                "up": view.up.tolist(), "light_direction": light.direction.tolist(),
                "light_color": light.color.tolist(), "spp": view_spp, "seed": number,
                "seeds": [number],
                "seconds": round(seconds, 2)})
            log(f"{view.label:<32} {seconds:6.1f} s  mean radiance {image[..., :3].mean():.5f}")
            _write_index(out, index)
    index["seconds"] = round(time.perf_counter() - started, 1)
    _write_index(out, index)
    return index


def _write_index(out: Path, index: dict) -> None:
    partial = out / (INDEX + ".partial")
    partial.write_text(json.dumps(index, indent=1) + "\n", encoding="utf-8")
    partial.replace(out / INDEX)


@dataclass(frozen=True)
class SuiteImage:
    """One committed reference view, read back."""

    view: SuiteView
    image: np.ndarray  #: (size, size, 4) float32 premultiplied linear RGBA, row 0 on top
    record: dict  #: its index.json entry


def read_suite(folder: Path) -> tuple[dict, list[SuiteImage]]:
    """The index and every view of a rendered set (OpenImageIO only)."""
    index = json.loads((folder / INDEX).read_text(encoding="utf-8"))
    images = []
    for record in index["views"]:
        view = SuiteView(record["cloud"], record["sun"], record["view"],
                         np.asarray(record["direction"]), np.asarray(record["up"]))
        images.append(SuiteImage(view, read_rgba(folder / record["file"]), record))
    return index, images


def noise_of(a: np.ndarray, b: np.ndarray, factor: int = 1) -> float:
    """Relative RMS of the noise of one of two independent renders of a view (RGB),
    ‖A − B‖ / (√2·‖(A, B)‖), after a factor× box filter of both."""
    from cloudbake.atlas.images import downsample

    a, b = (np.asarray(x, np.float64)[..., :3] for x in (a, b))
    if factor > 1:
        a, b = downsample(a, factor), downsample(b, factor)
    return float(np.sqrt(((a - b) ** 2).sum() / (0.5 * (a * a + b * b)).sum() / 2.0))


def render_again(folder: Path, label: str, seed_offset: int = 1000) -> tuple[SuiteImage,
                                                                              np.ndarray]:
    """(the committed view `label`, the same view rendered with another seed)."""
    index, images = read_suite(folder)
    item = next(s for s in images if s.view.label == label)
    cloud = suite_cloud(item.view.cloud)
    again = path_traced_image(cloud, [sun_light(item.view.sun)], ModelParams(),
                              item.view.direction, item.view.up, index["size"],
                              item.record["spp"], phase=PHASE, g=G,
                              resolution=resolution_for(cloud), max_depth=MAX_DEPTH,
                              seed=seed_offset + item.record["seed"])
    return item, again


def add_pass(out: Path, command: str, log: Callable[[str], None] = print) -> dict:
    """Render every view of the set in `out` once more with new seeds and average it in."""

    index, images = read_suite(out)
    started = time.perf_counter()
    for item in images:
        record = item.record
        passes = len(record["seeds"])
        t0 = time.perf_counter()
        seed = 1000 * passes + record["seed"]
        again = _render_view(item, record["spp"] // passes, seed, index)
        first = item.image.astype(np.float64)
        if passes == 1:
            record["noise_rel_rms"] = round(noise_of(first, again), 4)
            record["noise_rel_rms_eval"] = round(noise_of(first, again, EVAL_DOWNSAMPLE), 4)
        mean = (first * passes + again) / (passes + 1)
        write_rgba(out / record["file"], mean.astype(np.float32), half=True)
        record["seeds"].append(seed)
        record["spp"] = record["spp"] // passes * (passes + 1)
        record["seconds"] = round(record["seconds"] + time.perf_counter() - t0, 2)
        log(f"{item.view.label:<32} pass {passes + 1}: noise {record.get('noise_rel_rms')}")
        _write_index(out, index)
    index["commands"] = [*index.get("commands", [index["command"]]), command]
    index["seconds"] = round(index["seconds"] + time.perf_counter() - started, 1)
    _write_index(out, index)
    return index


def _render_view(item: SuiteImage, spp: int, seed: int, index: dict) -> np.ndarray:
    cloud = suite_cloud(item.view.cloud)
    return path_traced_image(cloud, [sun_light(item.view.sun)], ModelParams(),
                             item.view.direction, item.view.up, index["size"], spp,
                             phase=PHASE, g=G, resolution=index["clouds"][item.view.cloud][
                                 "resolution"], max_depth=MAX_DEPTH, seed=seed)
