"""Rendering the wide reference set (reference/wide.py) with Mitsuba 3, resumably; reading it.

Each view is rendered as two independent streams, A and B (their own seeds, the same spp);
both are committed as 48 px half-float RGBA EXRs, the view's image is their mean, and its
Monte Carlo noise is measured from their difference (suite_render.noise_of): the noise of the
mean at the evaluation size is noise_of(A, B, EVAL_FACTOR) / √2. A view whose noise exceeds
NOISE_LIMIT gets more samples in both streams (up to MAX_INCREASES times, at most SPP_CAP per
stream); if it still exceeds it, it is dropped and the index says why.

Resumable: a view is written (both EXRs staged and renamed, then the index staged and renamed)
as soon as it is finished; a run skips every view the index already lists (finished or
dropped). A kill at any moment leaves only whole files; a view whose images landed but whose
index entry did not is simply rendered again (deterministically the same). Within a view, the
renders are chunks of at most CHUNK_SPP samples, each kept in a work folder (outside the
committed set) as it finishes, so a view that needs 16384 spp per stream (two hours of the
2-core machine) resumes from its last finished chunk, not from nothing; a finished view's
chunks are deleted. A chunk is float32 whether read back or just rendered, so a resumed view is
bit for bit the one an uninterrupted run gives.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cloudbake.reference.cache import _installed, read_rgba, write_rgba
from cloudbake.reference.density import resolution_for, voxelize
from cloudbake.reference.pathtrace import VARIANT, path_traced_image
from cloudbake.reference.suite_render import MAX_DEPTH, PHASE, G, cloud_digest, noise_of
from cloudbake.reference.wide import (
    CLOUDS,
    EVAL_FACTOR,
    NOISE_LIMIT,
    SIZE,
    WideView,
    elevation_band,
    fold_of,
    wide_cloud,
    wide_sun,
    wide_views,
)
from cloudbake.shading.model import ModelParams

INDEX = "index.json"
#: spp of each stream on the first try, by view type: back- and side-scattered light under a
#: forward-peaked phase comes from rare paths (noisy); forward scattering converges fast.
#: From the older set's measured noise (tests/references/index.json).
FIRST_SPP = {"front": 2048, "side": 1024, "above": 1024, "below": 512, "shadowed": 512,
             "silver": 256}
#: Most spp of one stream; the noise a second try aims at (under the limit: the estimate
#: itself is noisy).
SPP_CAP, AIM = 16384, 0.9 * NOISE_LIMIT
#: How many times a noisy view's spp is raised before it is dropped.
MAX_INCREASES = 3
#: Most spp of one render call (a multiple of 256): what a stopped run can lose of a view.
CHUNK_SPP = 2048


def new_index(command: str) -> dict:
    """The index of an empty set: every input the images depend on."""
    params = ModelParams()
    return {"command": command, "size": SIZE, "eval_factor": EVAL_FACTOR,
            "noise_limit": NOISE_LIMIT, "phase": PHASE, "g": G, "albedo": params.albedo,
            "max_depth": MAX_DEPTH, "params": params.to_dict(), "mitsuba": _installed("mitsuba"),
            "variant": VARIANT, "folds": fold_of(), "clouds": {}, "views": [], "dropped": []}


def cloud_record(name: str) -> dict:
    """The index's description of one cloud: character, suns, particles, digest, resolution."""
    entry = wide_cloud(name)
    cloud = entry.build()
    return {"character": entry.character, "recipe": entry.recipe,
            "suns": [list(s) for s in entry.suns],
            "particles": len(cloud), "digest": cloud_digest(cloud),
            "resolution": resolution_for(cloud)}


def write_index(out: Path, index: dict) -> None:
    """index.json, staged and renamed (never half-written)."""
    partial = out / (INDEX + ".partial")
    partial.write_text(json.dumps(index, indent=1) + "\n", encoding="utf-8")
    partial.replace(out / INDEX)


def _stage(path: Path, image: np.ndarray) -> None:
    partial = path.with_name(path.stem + ".partial.exr")
    write_rgba(partial, image, half=True)
    partial.replace(path)


def _render(view: WideView, spp: int, seed: int, grid) -> np.ndarray:
    cloud = wide_cloud(view.cloud).build()
    return path_traced_image(cloud, [wide_sun(view.cloud, view.sun)], ModelParams(),
                             view.direction, view.up, SIZE, spp, phase=PHASE, g=G, grid=grid,
                             max_depth=MAX_DEPTH, seed=seed).astype(np.float64)


class Chunks:
    """The renders of one view, each cached in `work` (None: kept nowhere) as it finishes,
    named by the view, its cloud's digest, the seed and the spp."""

    def __init__(self, view: WideView, digest: str, grid, work: Path | None):
        self.view, self.grid, self.work = view, grid, work
        self.prefix = f"{view.label}-{digest[:12]}"

    def render(self, spp: int, seed: int) -> np.ndarray:
        """One render of `spp` samples at `seed`, float32-rounded (as float64)."""
        path = None if self.work is None else self.work / f"{self.prefix}-s{seed}-{spp}spp.exr"
        if path is not None and path.exists():
            return read_rgba(path).astype(np.float64)
        image = _render(self.view, spp, seed, self.grid).astype(np.float32)
        if path is not None:
            self.work.mkdir(parents=True, exist_ok=True)
            partial = path.with_name(path.stem + ".partial.exr")
            write_rgba(partial, image)
            partial.replace(path)
        return image.astype(np.float64)

    def mean(self, spp: int, first_seed: int) -> tuple[np.ndarray, list[int]]:
        """The mean of `spp` samples (a multiple of 256) rendered in chunks of at most
        CHUNK_SPP, chunk c at seed first_seed + 1000·c, and those seeds."""
        sizes = [CHUNK_SPP] * (spp // CHUNK_SPP) + ([spp % CHUNK_SPP] if spp % CHUNK_SPP else [])
        if len(sizes) > 99:  # chunk seeds 1000 apart stay below the next escalation's 100000
            raise ValueError(f"{spp} spp is over 99 chunks of {CHUNK_SPP}")
        total, seeds = 0.0, []
        for c, n in enumerate(sizes):
            seeds.append(first_seed + 1000 * c)
            total = total + n * self.render(n, seeds[-1])
        return total / spp, seeds

    def clear(self) -> None:
        """Delete this view's chunks (once it is committed or dropped)."""
        if self.work is not None:
            for path in self.work.glob(f"{self.prefix}-*.exr"):
                path.unlink()


def escalated_spp(spp: int, noise: float) -> int:
    """The spp per stream (a multiple of 256, at most SPP_CAP) that brings `noise`, measured
    at `spp`, down to AIM: Monte Carlo noise falls as 1/√spp."""
    return min(SPP_CAP, 256 * math.ceil(spp * (noise / AIM) ** 2 / 256))


def render_view(view: WideView, grid, log: Callable[[str], None],
                chunks: Chunks | None = None) -> tuple[dict, list]:
    """(its record without the command, [A, B]) of one view, escalating spp if noisy;
    its renders through `chunks` (default: cached nowhere)."""
    started = time.perf_counter()
    chunks = chunks or Chunks(view, "", grid, None)
    if 2 * view.number + 1 >= 1000:
        raise ValueError("the seeds of two views' chunks would collide")
    spp = FIRST_SPP[view.view]
    seeds: list[list[int]] = [[], []]
    streams = []
    for s in (0, 1):
        image, used = chunks.mean(spp, 2 * view.number + s)
        streams.append(image)
        seeds[s] += used
    noise = noise_of(*streams, EVAL_FACTOR) / math.sqrt(2.0)
    tries = 0
    while noise > NOISE_LIMIT and spp < SPP_CAP and tries < MAX_INCREASES:
        tries += 1
        total = escalated_spp(spp, noise)
        extra = total - spp
        log(f"{view.label}: noise {noise:.3f} at {spp} spp, adding {extra}")
        for s in (0, 1):
            more, used = chunks.mean(extra, 100000 * tries + 2 * view.number + s)
            streams[s] = (streams[s] * spp + more * extra) / total
            seeds[s] += used
        spp = total
        noise = noise_of(*streams, EVAL_FACTOR) / math.sqrt(2.0)
    light = wide_sun(view.cloud, view.sun)
    elevation, azimuth = wide_cloud(view.cloud).suns[view.sun]
    record = {
        "label": view.label, "cloud": view.cloud, "character": wide_cloud(view.cloud).character,
        "sun": view.sun, "elevation": elevation, "azimuth": azimuth,
        "band": elevation_band(elevation), "view": view.view, "number": view.number,
        "direction": view.direction.tolist(), "up": view.up.tolist(),
        "light_direction": light.direction.tolist(), "light_color": light.color.tolist(),
        "spp": spp, "seeds": seeds, "noise_rel_rms": round(noise_of(*streams) / math.sqrt(2), 4),
        "noise_rel_rms_eval": round(noise, 4),
        "seconds": round(time.perf_counter() - started, 1)}
    return record, streams


def render_wide(out: Path, command: str, *, limit: int | None = None,
                log: Callable[[str], None] = print, work: Path | None = None) -> dict:
    """Render every view of the set not yet in `out` (at most `limit`), committing each;
    each view's finished chunks kept in `work` until the view is (None: nowhere)."""
    out.mkdir(parents=True, exist_ok=True)
    for folder in (out, work):
        for stale in folder.glob("*.partial*") if folder is not None and folder.is_dir() else ():
            stale.unlink()  # a stage the last run was stopped in the middle of
    index = json.loads((out / INDEX).read_text("utf-8")) if (out / INDEX).exists() \
        else new_index(command)
    # A view dropped below the cap (by an older renderer that tried fewer increases) is tried
    # again; one dropped at the cap is final.
    index["dropped"] = [r for r in index["dropped"] if r["spp"] >= SPP_CAP or
                        r["why"].endswith("increases")]
    done = {r["label"] for r in index["views"]} | {r["label"] for r in index["dropped"]}
    grids: dict[str, object] = {}
    rendered = 0
    for view in wide_views():
        if view.label in done or (limit is not None and rendered >= limit):
            continue
        if view.cloud not in index["clouds"]:
            index["clouds"][view.cloud] = cloud_record(view.cloud)
        elif index["clouds"][view.cloud] != cloud_record(view.cloud):
            raise ValueError(f"cloud {view.cloud!r} differs from the one {out} was rendered "
                             "with: move the set aside and render it afresh")
        if view.cloud not in grids:
            cloud = wide_cloud(view.cloud).build()
            grids = {view.cloud: voxelize(cloud, ModelParams(),
                                          index["clouds"][view.cloud]["resolution"])}
        chunks = Chunks(view, index["clouds"][view.cloud]["digest"], grids[view.cloud], work)
        record, streams = render_view(view, grids[view.cloud], log, chunks)
        record["command"] = command
        if record["noise_rel_rms_eval"] > NOISE_LIMIT:
            record["why"] = (f"noise {record['noise_rel_rms_eval']} > {NOISE_LIMIT} at "
                             f"{record['spp']} spp per stream " + (
                                 "(the cap)" if record["spp"] >= SPP_CAP else
                                 f"after {MAX_INCREASES} increases"))
            index["dropped"].append(record)
        else:
            record["files"] = [f"{view.label}-a.exr", f"{view.label}-b.exr"]
            for name, image in zip(record["files"], streams, strict=True):
                _stage(out / name, image.astype(np.float32))
            index["views"].append(record)
        write_index(out, index)
        chunks.clear()
        rendered += 1
        log(f"{view.label:<34} {record['seconds']:7.1f} s  spp {record['spp']:5d}  noise "
            f"{record['noise_rel_rms_eval']:.3f}  ({len(index['views'])} done, "
            f"{len(index['dropped'])} dropped)")
    return index


def read_wide(folder: Path) -> tuple[dict, list[tuple[dict, np.ndarray, list[np.ndarray]]]]:
    """(index, [(record, mean image, [A, B])]) of every finished view (OpenImageIO only)."""
    index = json.loads((folder / INDEX).read_text(encoding="utf-8"))
    views = []
    for record in index["views"]:
        streams = [read_rgba(folder / name).astype(np.float64) for name in record["files"]]
        views.append((record, 0.5 * (streams[0] + streams[1]), streams))
    return index, views


def all_clouds() -> tuple[str, ...]:
    """The names of the set's clouds, in definition order."""
    return tuple(c.name for c in CLOUDS)
