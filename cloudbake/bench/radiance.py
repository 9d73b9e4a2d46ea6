"""Every model's radiance error against the committed path-traced reference set.

The set is tests/references (cloudbake/reference/suite.py, rendered by
benchmarks/render_suite.py). A model is rendered for each view with the GL eye pass at 4× the
reference's size and box-filtered to it (the film's box filter), then per view:

- relative RMS: ‖C − R‖ / ‖R‖ over RGB, both box-filtered 2× further (24 px), which halves the
  path tracer's per-pixel noise without blurring what the models get wrong (their errors span
  whole sides of the cloud);
- HDR-FLIP (Andersson et al. 2021, the `flip-evaluator` package): the mean of its error map on
  the full-size RGB, its exposures taken from the reference.

A split's figures: relative RMS = √(mean over its views of e_v²) (each view weighs alike, as
for `calibrated`), HDR-FLIP = the mean over its views, light-pass seconds = the mean per
(cloud, sun) of the model's light pass.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cloudbake.atlas.images import downsample
from cloudbake.gl.target import FloatTarget
from cloudbake.reference.suite import EVAL_DOWNSAMPLE, suite_cloud, sun_light
from cloudbake.reference.suite_render import SuiteImage, cloud_digest, read_suite
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade

SUPERSAMPLE = 4
#: The committed set, beside the tests that read it.
SUITE = Path(__file__).resolve().parents[2] / "tests" / "references"
SPLITS = ("fitting", "held_out")


@dataclass(frozen=True)
class Group:
    """The views of one cloud under one sun: one light pass serves them all."""

    cloud: Cloud
    light: Light
    views: list[SuiteImage]

    @property
    def split(self) -> str:
        return self.views[0].view.split


def suite_groups(folder: Path = SUITE, split: str | None = None) -> list[Group]:
    """The set's views grouped by (cloud, sun), `split` only if given.

    Raises ValueError where a cloud no longer matches the one rendered (its digest in the
    index): the references would judge a different cloud.
    """
    index, images = read_suite(folder)
    groups: dict[tuple[str, str], list[SuiteImage]] = {}
    for item in images:
        if split is None or item.view.split == split:
            groups.setdefault((item.view.cloud, item.view.sun), []).append(item)
    out = []
    for (name, sun), views in groups.items():
        cloud = suite_cloud(name)
        if cloud_digest(cloud) != index["clouds"][name]["digest"]:
            raise ValueError(f"cloud {name!r} differs from the one {folder} was rendered with: "
                             "re-render it (benchmarks/render_suite.py)")
        out.append(Group(cloud, sun_light(sun), views))
    return out


def with_albedo(cloud: Cloud, albedo: float) -> Cloud:
    """The cloud with every particle's albedo set to the model's (the references have none)."""
    return dataclasses.replace(cloud, albedo=np.full_like(cloud.albedo, albedo))


def render_rows(ctx, cloud: Cloud, lights: list[Light], lit: np.ndarray, params: ModelParams,
                views: Iterable[SuiteImage]) -> list[np.ndarray]:
    """Each view's (size, size, 4) float64 premultiplied RGBA through one EyePass, from 4×."""
    views = list(views)
    size = views[0].image.shape[0]
    big = size * SUPERSAMPLE
    eye = EyePass(ctx, cloud, lights, lit, params)
    target = FloatTarget(ctx, big)
    images = []
    try:
        for item in views:
            target.clear()
            eye.render(target, (0, 0, big, big), item.view.direction, item.view.up)
            images.append(downsample(target.read(), SUPERSAMPLE).astype(np.float64))
    finally:
        eye.release()
        target.release()
    return images


def model_images(ctx, group: Group, params: ModelParams) -> tuple[list[np.ndarray], float]:
    """(the model's image of each view of `group`, its light-pass seconds)."""
    cloud = with_albedo(group.cloud, params.albedo)
    shaded = shade(ctx, cloud, [group.light], params)
    return (render_rows(ctx, cloud, [group.light], shaded.eye_lit, params, group.views),
            float(sum(shaded.seconds)))


def relative_rms(image: np.ndarray, reference: np.ndarray) -> float:
    """‖C − R‖ / ‖R‖ over RGB after a further EVAL_DOWNSAMPLE× box filter of both."""
    c = downsample(np.asarray(image, np.float64)[..., :3], EVAL_DOWNSAMPLE)
    r = downsample(np.asarray(reference, np.float64)[..., :3], EVAL_DOWNSAMPLE)
    return float(np.sqrt(((c - r) ** 2).sum() / (r * r).sum()))


def hdr_flip(image: np.ndarray, reference: np.ndarray) -> float:
    """Mean HDR-FLIP of the RGB (flip-evaluator; exposures from the reference)."""
    # One OpenMP thread unless the caller chose: on 48 px images starting the threads costs
    # 10× the work on a busy 2-core machine (measured). Read once, when the library loads.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import flip_evaluator

    ref = np.ascontiguousarray(np.maximum(reference[..., :3], 0.0), dtype=np.float32)
    test = np.ascontiguousarray(np.maximum(image[..., :3], 0.0), dtype=np.float32)
    _, mean, _ = flip_evaluator.evaluate(ref, test, "HDR", applyMagma=False)
    return float(mean)


def model_rows(ctx, groups: list[Group], name: str, params: ModelParams,
               flip: bool = True) -> list[dict]:
    """One row per view: model, view, split, rel_rms, flip (None unless `flip`), seconds."""
    rows = []
    if groups:  # untimed: the first light pass of a model compiles its shaders
        shade(ctx, with_albedo(groups[0].cloud, params.albedo), [groups[0].light], params)
    for group in groups:
        images, seconds = model_images(ctx, group, params)
        for item, image in zip(group.views, images, strict=True):
            rows.append({"model": name, "view": item.view.label, "split": item.view.split,
                         "rel_rms": relative_rms(image, item.image),
                         "flip": hdr_flip(image, item.image) if flip else None,
                         "light_seconds": seconds})
    return rows


def summarise(rows: list[dict]) -> list[dict]:
    """Per (model, split): rel_rms (√ mean e²), flip (mean), light_seconds (mean), views."""
    out = []
    for model in dict.fromkeys(r["model"] for r in rows):
        for split in SPLITS:
            mine = [r for r in rows if r["model"] == model and r["split"] == split]
            if not mine:
                continue
            flips = [r["flip"] for r in mine if r["flip"] is not None]
            out.append({
                "model": model, "split": split, "views": len(mine),
                "rel_rms": float(np.sqrt(np.mean([r["rel_rms"] ** 2 for r in mine]))),
                "flip": float(np.mean(flips)) if flips else None,
                "light_seconds": float(np.mean(list({r["view"].rsplit("-", 1)[0]:
                                                     r["light_seconds"] for r in mine}.values()))),
            })
    return out
