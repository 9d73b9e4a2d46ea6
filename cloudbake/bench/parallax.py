"""The impostor panel with parallax (README, "Depth maps and parallax"): the bake's frame-count
settings baked again with their depth map (`--maps depth`: the same eye pass, one more
attachment) and reconstructed through it (runtime.reconstruct(depth=)), judged as the bake
rows are: colour against the direct render, alpha against the transmittance oracle, at the
same seeded views. The plain rows are the bake rows of the same N and tile. The volumetric
rows bake the spread map too (`--maps depth,spread`: the same attachment's second channel) and
march each frame as a volume (runtime.reconstruct(depth=, spread=); README, "Volumetric
parallax").
"""

from __future__ import annotations

import math

import numpy as np

from cloudbake.atlas.runtime import reconstruct
from cloudbake.bench.errors import relative_rms
from cloudbake.bench.sweep import SweepPlan, best_of, sweep_row
from cloudbake.config import BakeOptions
from cloudbake.plan import plan_cloud
from cloudbake.records import cloud_manifest
from cloudbake.scene import Cloud, Light, Scene
from cloudbake.shading.frames import render_atlas_and_half

#: The reconstruction error the frames-needed table is read at (relative RMS of alpha).
TARGET_ERROR = 0.10
STAGE = "parallax"
VOLUME = "volumetric"


def parallax_rows(ctx, cloud: Cloud, lights: list[Light], plan: SweepPlan, judge, shaded
                  ) -> list[dict]:
    """Two rows per N in plan.parallax: seconds of the frames with depth and errors with
    parallax; seconds of the frames with depth and spread and errors with volumetric
    parallax (`judge`: bench/accuracy.py's views, direct renders and oracle alphas)."""
    scene = Scene(source="sweep", clouds=[cloud], lights=lights)
    rows = []
    for n in plan.parallax:
        options = BakeOptions(frames=n, tile=plan.parallax_tile)
        p = plan_cloud(cloud, options)
        (atlas, _, depth), seconds = best_of(plan.repeats, lambda o=options, p=p: (
            render_atlas_and_half(ctx, cloud, lights, shaded.lit, o.model, p.layout, p.atlas,
                                  half=False, depth=True)))
        manifest = cloud_manifest(cloud, p, scene, options)
        # Sampled per displayed pixel, as an engine samples the frames (the plain rows'
        # bilinear magnification is that same per-pixel sampling for unshifted frames).
        shown = np.stack([reconstruct(atlas, manifest, d, depth=depth, size=plan.display)
                          for d in judge.directions])
        rows.append(_row(STAGE, f"N{n} t{plan.parallax_tile} parallax",
                         f"render_atlas + depth ({n}×{n} frames)", seconds, n, plan, shown,
                         judge))
        (_, _, maps), seconds = best_of(plan.repeats, lambda o=options, p=p: (
            render_atlas_and_half(ctx, cloud, lights, shaded.lit, o.model, p.layout, p.atlas,
                                  half=False, depth=True, spread=True)))
        shown = np.stack([reconstruct(atlas, manifest, d, depth=maps[..., 0],
                                      spread=maps[..., 1], size=plan.display)
                          for d in judge.directions])
        rows.append(_row(VOLUME, f"N{n} t{plan.parallax_tile} volumetric",
                         f"render_atlas + depth + spread ({n}×{n} frames)", seconds, n, plan,
                         shown, judge))
    return rows


def _row(stage: str, setting: str, what: str, seconds: float, n: int, plan: SweepPlan,
         shown: np.ndarray, judge) -> dict:
    alpha = np.abs(shown[..., 3] - np.stack(judge.alpha))
    return sweep_row(
        stage, stage, setting, what, seconds, method="exact", frames=n,
        tile=plan.parallax_tile, supersample=1,
        recon_rel_rms=relative_rms(shown, np.stack([judge.direct(d) for d in judge.directions])),
        alpha_rel_rms=relative_rms(shown[..., 3], np.stack(judge.alpha)),
        alpha_mean_abs=float(alpha.mean()), alpha_max_abs=float(alpha.max()))


def frames_needed(points: list[tuple[int, float]], target: float = TARGET_ERROR
                  ) -> float | None:
    """N at which the error falls to `target`, log–log interpolated between the measured
    (N, error) points that straddle it; None when no measured point reaches it."""
    points = sorted(points)
    for (n0, e0), (n1, e1) in zip(points, points[1:], strict=False):
        if e0 <= target:
            return float(n0)
        if e1 <= target:
            t = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(n0) + t * (math.log(n1) - math.log(n0)))
    return float(points[-1][0]) if points and points[-1][1] <= target else None


def parallax_notes(rows: list[dict]) -> list[str]:
    """The frames needed for TARGET_ERROR with and without parallax, and the depth's cost."""
    plain = _plain(rows)
    with_depth = [r for r in rows if r["stage"] == STAGE]
    volume = [r for r in rows if r["stage"] == VOLUME]
    if not with_depth:
        return []
    pairs = [(r, plain.get((r["frames"], r["tile"]))) for r in with_depth]
    pairs = [(r, q) for r, q in pairs if q is not None]

    def needed(chosen: list[dict]) -> str:
        n = frames_needed([(r["frames"], r["alpha_rel_rms"]) for r in chosen])
        return "beyond the grids measured" if n is None else f"{n:.1f}×{n:.1f}"
    costs = ", ".join(f"N{r['frames']} {r['seconds'] / q['seconds']:.2f}×" for r, q in pairs)
    spread_costs = ", ".join(f"N{r['frames']} {r['seconds'] / q['seconds']:.2f}×"
                             for r in volume for q in [plain.get((r["frames"], r["tile"]))]
                             if q is not None)
    return [f"parallax: frames for alpha relative RMS {TARGET_ERROR}: plain "
            f"{needed([q for _, q in pairs])}, parallax {needed(with_depth)}, volumetric "
            f"{needed(volume) if volume else 'not measured'}; frames rendered with the depth "
            f"map / without: {costs}; with depth and spread / without: {spread_costs or '-'} "
            "(best of the repeats, one run)"]


def _plain(rows: list[dict]) -> dict[tuple[int, int], dict]:
    """(frames, tile) → the bake row of that grid and tile, not supersampled."""
    return {(r["frames"], r["tile"]): r for r in rows
            if r["stage"] == "bake" and r["supersample"] == 1}


def format_parallax_table(rows: list[dict]) -> list[str]:
    """Lines: N, colour and alpha relative RMS plain and with parallax."""
    plain = _plain(rows)
    volume = {(r["frames"], r["tile"]): r for r in rows if r["stage"] == VOLUME}
    lines = []
    for r in (r for r in rows if r["stage"] == STAGE):
        q = plain.get((r["frames"], r["tile"]))
        if q is None:
            continue
        v = volume.get((r["frames"], r["tile"]))
        if not lines:
            lines.append(f"{'parallax':<11} {'frames':<8} {'colour plain':>12} "
                         f"{'parallax':>9} {'volumetric':>10} {'α rel plain':>12} "
                         f"{'parallax':>9} {'volumetric':>10}")
        lines.append(f"{'':<11} {r['frames']:<8} {q['recon_rel_rms']:>12.3f} "
                     f"{r['recon_rel_rms']:>9.3f} {_num(v, 'recon_rel_rms'):>10} "
                     f"{q['alpha_rel_rms']:>12.3f} {r['alpha_rel_rms']:>9.3f} "
                     f"{_num(v, 'alpha_rel_rms'):>10}")
    return lines


def _num(row: dict | None, key: str) -> str:
    return "-" if row is None else f"{row[key]:.3f}"
