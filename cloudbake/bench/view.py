"""The page's frame rate in headless Chromium (SwiftShader): 1, 50 and 200 clouds in one run.

One small cloud is baked once; N copies of it share its atlas through one packed manifest
(as an engine instances a bake), laid on a square grid at cloud altitude and all in view.
The frame rate is the page's own requestAnimationFrame loop with Chromium's frame-rate cap
off, counted over a fixed number of frames after a warm-up; the best of ROUNDS rounds over
all counts; ratios are within one run.
"""

from __future__ import annotations

import copy
import json
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np

from cloudbake.atlas.manifest import build_packed_manifest, write_manifest

COUNTS = (1, 50, 200)
SIZE = (1280, 720)
WARMUP_FRAMES = 10
MEASURED_FRAMES = 60
#: Rounds over all counts, each count once per round; each count's best round is kept (a
#: shared machine's load comes and goes, and rounds spread it over every count alike).
ROUNDS = 3
#: Uncapped frames: the frame rate the renderer reaches, not the display's 60 Hz.
UNCAPPED = ("--disable-frame-rate-limit", "--disable-gpu-vsync")
SPACING = 3.0  # grid step, in cloud radii


def _baked_cloud(folder: Path) -> Path:
    from cloudbake.bake import bake_stage
    from cloudbake.config import resolve_options
    from cloudbake.generate import generate_stage

    stage = folder / "cumulus.usda"
    generate_stage("cumulus", str(stage), particles=2000)
    options = resolve_options(None, {"bake": {"frames": 8, "tile": 128, "format": ["png"]}})
    bake_stage(str(stage), str(folder / "one"), options)
    return folder / "one" / "cumulus"


def instanced_bake(cloud: Path, count: int, out: Path) -> tuple[Path, np.ndarray, float]:
    """A packed bake folder of `count` copies of one cloud's bake on a grid; (folder, grid
    centre, grid half-width)."""
    manifest = json.loads((cloud / "atlas.json").read_text())
    section = manifest["cloudbake"]
    radius = section["bounds"]["radius"]
    side = math.ceil(math.sqrt(count))
    base = np.array(section["bounds"]["centre"])
    copies = []
    for i in range(count):
        offset = SPACING * radius * np.array([i % side - (side - 1) / 2, 0.0,
                                              i // side - (side - 1) / 2])
        m = copy.deepcopy(manifest)
        m["cloudbake"]["cloud"] = {"name": f"cumulus_{i:03d}", "prim": f"/cumulus_{i:03d}"}
        m["cloudbake"]["bounds"]["centre"] = [round(float(v), 6) for v in base + offset]
        copies.append(m)
    size = manifest["meta"]["size"]
    packed = build_packed_manifest(copies, [(0, 0, size["w"], size["h"])] * count,
                                   (size["w"], size["h"]), "instanced (benchmark)")
    out.mkdir(parents=True)
    write_manifest(out / "atlas.json", packed)
    for name in ("atlas.png", "depth.png", "depth.exr"):  # the depth map, where baked
        if (cloud / name).is_file():
            shutil.copy(cloud / name, out / name)
    return out, base, SPACING * radius * side / 2


def _fps(folder: Path, centre: np.ndarray, half_width: float) -> tuple[float, str]:
    from cloudbake.view.app import prepare, served_page, view_query

    # From the grid's south side, above it, every cloud in a 60° view.
    eye = centre + np.array([0.0, 1.2 * half_width + 500.0, 2.2 * half_width + 2000.0])
    query = view_query(eye, centre, 60.0)
    with served_page(prepare(folder), query, SIZE, extra_args=UNCAPPED) as page:
        start = page.page.evaluate("() => window.cloudbake.frames") + WARMUP_FRAMES
        page.page.wait_for_function(f"() => window.cloudbake.frames >= {start}")
        return _window_fps(page.page), page.version


def _window_fps(page) -> float:
    """Frames per second over the next MEASURED_FRAMES frames, by the page's own clock."""
    t0 = page.evaluate("() => [window.cloudbake.frames, performance.now()]")
    page.wait_for_function(f"() => window.cloudbake.frames >= {t0[0] + MEASURED_FRAMES}",
                           timeout=600_000)
    t1 = page.evaluate("() => [window.cloudbake.frames, performance.now()]")
    return (t1[0] - t0[0]) / ((t1[1] - t0[1]) / 1000.0)


def bench_view(counts: tuple[int, ...] = COUNTS) -> list[dict]:
    """One row per cloud count: frames per second and the ratio to the first count's."""
    best = dict.fromkeys(counts, 0.0)
    with tempfile.TemporaryDirectory() as tmp:
        cloud = _baked_cloud(Path(tmp))
        bakes = {n: instanced_bake(cloud, n, Path(tmp) / f"x{n}") for n in counts}
        for _ in range(ROUNDS):
            for count in counts:
                fps, version = _fps(*bakes[count])
                best[count] = max(best[count], fps)
    rows = [{"clouds": n, "fps": round(fps, 1), "chromium": version,
             "size": f"{SIZE[0]}x{SIZE[1]}"} for n, fps in best.items()]
    for row in rows:
        row["fps_ratio"] = round(row["fps"] / rows[0]["fps"], 3)
    return rows


def format_view_table(rows: list[dict]) -> str:
    lines = [f"view: headless Chromium {rows[0]['chromium']} (SwiftShader), {rows[0]['size']}",
             f"{'clouds':>7} {'fps':>8} {'fps / fps(1)':>13}"]
    lines += [f"{r['clouds']:>7} {r['fps']:>8.1f} {r['fps_ratio']:>13.3f}" for r in rows]
    return "\n".join(lines)
