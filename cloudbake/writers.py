"""The files of a bake, each written by one writer from arrays the bake has computed.

A writer is an independent job: it takes what it needs (a CloudResult and the options), writes
its files into the staging folder and returns the facts the report records (possibly none).
Writers share no state, so they can run in any order or at once; a new output (six-way maps,
say) is one more writer in CLOUD_WRITERS, not an edit of the bake. The bake runs them as jobs of
a WriteQueue (submit_cloud): a cloud's PNG, EXR and preview side by side, beside the next
cloud's frames.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Future
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path

import numpy as np

from cloudbake.atlas.depth import depth_jobs
from cloudbake.atlas.exposure import Exposure, expose
from cloudbake.atlas.gpu import file_blocks, write_cloud_textures
from cloudbake.atlas.images import write_exr, write_png, write_rgba8
from cloudbake.atlas.manifest import build_packed_manifest, write_manifest
from cloudbake.atlas.pack import PACKING_METHOD, Packing
from cloudbake.atlas.png_file import png_threads, write_png_residuals
from cloudbake.atlas.preview import compose_preview
from cloudbake.atlas.sixway import (
    NEGATIVE,
    POSITIVE,
    sixway_jobs,
    write_sixway_exr,
    write_sixway_png,
)
from cloudbake.atlas.sixway_preview import compose_sixway_preview
from cloudbake.config import BakeOptions
from cloudbake.export.gltf import write_glb
from cloudbake.output import write_json
from cloudbake.scene import Cloud, Scene
from cloudbake.usd.write import write_shade_layer
from cloudbake.write_queue import WriteQueue


@dataclass(frozen=True)
class CloudResult:
    """What the bake computed for one cloud: everything its writers need."""

    cloud: Cloud
    folder: Path  #: the cloud's folder in the staging directory (exists)
    image: np.ndarray | None  #: (H, W, 4) float32 premultiplied atlas, row 0 on top
    manifest: dict  #: the cloud's own manifest (also when packed)
    lit: np.ndarray  #: (lights, n, 3) L_k,l of the light pass
    colour: np.ndarray  #: (n, 3) linear display colour of each particle
    opacity: np.ndarray  #: (n,) display opacity of each particle
    packed: bool = False  #: its atlas is a region of the packed one (written there)
    #: --maps: name → (H, W, 4) float32 premultiplied, tiled like `image` (atlas/sixway.py)
    maps: dict[str, np.ndarray] = field(default_factory=dict)
    exposure: Exposure | None = None  #: of atlas.png, preview.png and the glTF colours
    display: np.ndarray | None = None  #: the atlas at its exposure (None: the atlas itself)
    #: `image` as float16, read back by the GL (atlas.exr's values; None: the writer rounds)
    half: np.ndarray | None = None
    #: --maps depth: (H, W) float32 depth in radii, tiled like `image` (atlas/depth.py)
    depth: np.ndarray | None = None
    #: --maps spread: (H, W) float32 spread of each texel's depths in radii (atlas/depth.py)
    spread: np.ndarray | None = None
    #: atlas.png's (H, W, 4) uint8 texels as PNG's Paeth filter makes them, by the GL
    #: (atlas/gl_pixels.py; None: the writer makes the texels from `shown`)
    png_residuals: np.ndarray | None = None

    @property
    def factor(self) -> float:
        return 1.0 if self.exposure is None else self.exposure.factor

    @property
    def shown(self) -> np.ndarray | None:
        """What the 8-bit outputs show: the atlas at its exposure (the EXR gets `image`)."""
        return self.image if self.display is None else self.display


def with_exposure(result: CloudResult, exposure: Exposure) -> CloudResult:
    """`result` with its exposure, and the atlas at it (computed once for every writer)."""
    shown = expose(result.image, exposure.factor)
    return replace(result, exposure=exposure,
                   display=None if shown is result.image else shown)


Writer = Callable[[CloudResult, BakeOptions], dict]


def atlas_jobs(folder: Path, image: np.ndarray, manifest: dict, options: BakeOptions,
               display: np.ndarray | None = None) -> list[Callable[[], None]]:
    """atlas.json and the atlas images of one manifest into `folder`, as independent jobs
    (the PNG first: it is the longest). The EXR is `image`, the exact linear bake; the PNG
    `display`, the bake at its exposure (default: `image`)."""
    jobs = [partial(write_manifest, folder / "atlas.json", manifest)]
    if "png" in options.format:
        shown = image if display is None else display
        jobs.insert(0, partial(write_png, folder / "atlas.png", shown, alpha=options.alpha))
    if "exr" in options.format:
        jobs.append(partial(write_exr, folder / "atlas.exr", image))
    return jobs


def write_cloud_atlas_json(result: CloudResult, options: BakeOptions) -> dict:
    if not result.packed:  # a packed atlas is written once, at the top of the bake
        write_manifest(result.folder / "atlas.json", result.manifest)
    if result.exposure is None:
        return {}
    return {"exposure": {"factor": result.factor, "rule": result.exposure.rule,
                         "clipped_share": round(result.exposure.clipped_texels, 6)}}


def write_cloud_png(result: CloudResult, options: BakeOptions) -> dict:
    if result.packed or "png" not in options.format:
        return {}
    if result.png_residuals is not None:  # png_pixels's texels, deflated by zlib-ng
        write_png_residuals(result.folder / "atlas.png", result.png_residuals,
                            png_threads())
    else:
        write_png(result.folder / "atlas.png", result.shown, alpha=options.alpha)
    return {}


def writes_own_exr(options: BakeOptions, packed: bool) -> bool:
    """Whether a cloud gets an atlas.exr of its own (not with --pack, nor without EXR)."""
    return not packed and "exr" in options.format


def write_cloud_exr(result: CloudResult, options: BakeOptions) -> dict:
    if writes_own_exr(options, result.packed):
        write_exr(result.folder / "atlas.exr",
                  result.image if result.half is None else result.half)
    return {}


def write_cloud_glb(result: CloudResult, options: BakeOptions) -> dict:
    cloud = result.cloud
    colour = result.colour * result.factor  # the glTF colours at the 8-bit outputs' exposure
    clipped = write_glb(result.folder / "particles.glb", cloud.positions,
                        np.concatenate([colour, result.opacity[:, None]], axis=1),
                        cloud.radii, name=cloud.name)
    return {"glb_clipped_components": int(clipped)}


def write_cloud_preview(result: CloudResult, options: BakeOptions) -> dict:
    if result.maps:  # a six-way bake: one view under four suns
        pixels = compose_sixway_preview(result.maps[POSITIVE], result.maps[NEGATIVE],
                                        result.manifest, result.factor)
    else:
        pixels = compose_preview(result.shown, result.manifest)
    write_rgba8(result.folder / "preview.png", pixels)
    return {}


def write_cloud_sixway_png(result: CloudResult, options: BakeOptions) -> dict:
    if not result.maps or result.packed or "png" not in options.format:
        return {}
    return write_sixway_png(result.folder, result.maps, options.alpha)


def write_cloud_sixway_exr(result: CloudResult, options: BakeOptions) -> dict:
    if result.maps and not result.packed and "exr" in options.format:
        write_sixway_exr(result.folder, result.maps)
    return {}


def write_cloud_depth(result: CloudResult, options: BakeOptions) -> dict:
    if result.depth is not None and not result.packed:
        for job in depth_jobs(result.folder, result.depth, options.format, result.spread):
            job()
    return {}


def write_cloud_texture_files(result: CloudResult, options: BakeOptions) -> dict:
    """--texture: the atlas (at atlas.png's exposure) and its maps as GPU textures."""
    if not options.texture or result.packed:
        return {}
    tile = result.manifest["cloudbake"]["tile"]
    blocks = file_blocks(result.manifest["cloudbake"]["textures"])
    return write_cloud_textures(result.folder, result.shown, result.maps, tile["cell"],
                                tile["gutter"], options.texture, options.maps, result.depth,
                                result.spread, blocks)


#: The writers of each cloud's folder, longest first: its GPU textures (--texture), its atlas
#: files one by one (so that the PNG and the EXR encode side by side), the six-way and depth
#: maps' (with --maps), the preview, the manifest and the glb.
CLOUD_WRITERS: tuple[Writer, ...] = (write_cloud_texture_files, write_cloud_png,
                                     write_cloud_sixway_png, write_cloud_exr,
                                     write_cloud_sixway_exr, write_cloud_depth,
                                     write_cloud_preview, write_cloud_atlas_json,
                                     write_cloud_glb)
#: The writers that need the atlas alone (not its maps, exposure or manifest): the bake submits
#: them as soon as the atlas is read back; LATE_WRITERS once the rest is known.
EARLY_WRITERS: tuple[Writer, ...] = (write_cloud_exr,)
LATE_WRITERS = tuple(w for w in CLOUD_WRITERS if w not in EARLY_WRITERS)


def submit_cloud(result: CloudResult, options: BakeOptions, writes: WriteQueue,
                 writers: Sequence[Writer] = CLOUD_WRITERS) -> list[Future]:
    """Every writer of one cloud as a job of `writes`; merged_facts of them once done."""
    return [writes.submit(writer, result, options) for writer in writers]


def merged_facts(jobs: Sequence[Future]) -> dict:
    """The facts of finished writer jobs, merged in their order (as write_cloud merges)."""
    facts: dict = {}
    for job in jobs:
        facts.update(job.result())
    return facts


def write_shading(staging: Path, scene: Scene, results: Sequence[CloudResult]) -> None:
    """particles.usda: every cloud's per-particle colours as a layer over the input."""
    write_shade_layer(staging / "particles.usda", scene,
                      {r.cloud.path: r.lit for r in results},
                      {r.cloud.path: r.colour for r in results},
                      {r.cloud.path: r.opacity for r in results})


class PackedAtlas:
    """--pack: each cloud's atlas, rendered as it would be alone, copied into its region of
    one image as it comes (so no cloud's image is kept); the manifests merged at the end."""

    def __init__(self, packing: Packing):
        self.packing = packing
        self.image = np.zeros((packing.height, packing.width, 4), dtype=np.float32)
        self.manifests: list[dict] = []
        self.maps: dict[str, np.ndarray] = {}  #: --maps: each map packed like `image`
        self.depth: np.ndarray | None = None  #: --maps depth, packed like `image`
        self.spread: np.ndarray | None = None  #: --maps spread, packed like `image`
        self.regions: list[tuple[int, int, int, int]] = []
        self.factors: list[float] = []

    def add(self, result: CloudResult) -> dict:
        """Copy one cloud's atlas in; its region as a report entry."""
        x, y, w, h = self.packing.regions[result.cloud.path]
        self.image[y : y + h, x : x + w] = result.image
        for name, image in result.maps.items():
            packed = self.maps.setdefault(name, np.zeros_like(self.image))
            packed[y : y + h, x : x + w] = image
        if result.depth is not None:
            if self.depth is None:
                self.depth = np.zeros(self.image.shape[:2], dtype=np.float32)
            self.depth[y : y + h, x : x + w] = result.depth
        if result.spread is not None:
            if self.spread is None:
                self.spread = np.zeros(self.image.shape[:2], dtype=np.float32)
            self.spread[y : y + h, x : x + w] = result.spread
        self.manifests.append(result.manifest)
        self.regions.append((x, y, w, h))
        self.factors.append(result.factor)
        return {"x": x, "y": y, "w": w, "h": h}

    def _display(self) -> np.ndarray:
        """The packed atlas for atlas.png: each region at its own cloud's exposure."""
        if all(f == 1.0 for f in self.factors):
            return self.image
        display = self.image.copy()
        for (x, y, w, h), factor in zip(self.regions, self.factors, strict=True):
            display[y : y + h, x : x + w] = expose(self.image[y : y + h, x : x + w], factor)
        return display

    def write(self, staging: Path, options: BakeOptions, writes: WriteQueue | None = None
              ) -> None:
        """atlas.json and the atlas images at the top of the bake (as jobs of `writes`)."""
        manifest = build_packed_manifest(self.manifests, self.regions,
                                         (self.packing.width, self.packing.height),
                                         PACKING_METHOD)
        jobs = atlas_jobs(staging, self.image, manifest, options, self._display())
        if self.maps:
            jobs += sixway_jobs(staging, self.maps, options.format, options.alpha)
        if self.depth is not None:
            jobs += depth_jobs(staging, self.depth, options.format, self.spread)
        for job in jobs:
            if writes is None:
                job()
            else:
                writes.submit(job)


def write_report(staging: Path, report: dict) -> dict:
    """report.json, last: it lists every file in the folder, itself included."""
    outputs = [str(p.relative_to(staging)) for p in staging.rglob("*") if p.is_file()]
    report = dict(report, outputs=sorted([*outputs, "report.json"]))
    write_json(staging / "report.json", report)
    return report
