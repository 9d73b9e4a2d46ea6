"""`cloudbake bench --flight`: one flight through a generated field, in one run, in every
mode (seconds per frame, rms against direct), a sweep of the translation tolerance, and the
texture pool's memory on a large field (runtime spec; README, "Flying through the clouds")."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cloudbake.fly.path import generated_views
from cloudbake.fly.render import MODES, FlyRenderer, FrameStats
from cloudbake.generate import cumulus_arrays, sun
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade

SWEEP_DEG = (0.03, 0.0625, 0.125, 0.25, 0.5, 1.0, 2.0)
SIZE = (1280, 720)


def flight_field(count: int, particles: int, seed: int = 7) -> list[Cloud]:
    """`count` cumulus of `particles` each, 150–400 m across, on a jittered grid 600 m apart."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(count)))
    clouds = []
    for i in range(count):
        centre = (np.array([i % side, i // side], dtype=float) - (side - 1) / 2) * 600.0
        centre += rng.uniform(-120.0, 120.0, 2)
        positions, radii = cumulus_arrays(rng, particles, float(rng.uniform(150, 400)), centre)
        clouds.append(Cloud.from_arrays(f"c{i:03d}", positions, radii, path=f"/World/c{i:03d}"))
    return clouds


def _renderers(ctx, clouds, lits, tolerances, size):
    params = ModelParams()
    return [FlyRenderer(ctx, clouds, [sun()], lits, params, *size, t) for t in tolerances]


def bench_flight(*, clouds: int = 24, particles: int = 800, frames: int = 48,
                 size: tuple[int, int] = SIZE, sweep=SWEEP_DEG, pool_clouds: int = 500,
                 echo: Callable[[str], None] = print) -> dict:
    """Rows per mode and per swept tolerance, and the pool's figures on `pool_clouds`."""
    ctx = shared_context()
    field = flight_field(clouds, particles)
    lits = [shade(ctx, c, [sun()], ModelParams()).lit for c in field]
    tolerances = sorted(set(sweep) | {0.125})
    dynamic = _renderers(ctx, field, lits, tolerances, size)
    views = generated_views("through", dynamic[0].bounds, frames, *size, 60.0)
    seconds = {"direct": [], **{t: [] for t in tolerances}}
    errors = {t: [] for t in tolerances}
    updates = {t: 0 for t in tolerances}
    for view in views:
        reference, spent, _ = _timed(dynamic[0], view, "direct")
        seconds["direct"].append(spent)
        for tolerance, renderer in zip(tolerances, dynamic, strict=True):
            image, spent, stats = _timed(renderer, view, "dynamic")
            seconds[tolerance].append(spent)
            errors[tolerance].append(float(np.sqrt(np.mean((image - reference) ** 2))))
            updates[tolerance] += stats.updates
    for renderer in dynamic:
        renderer.release()
    direct_s = float(np.mean(seconds["direct"]))
    modes = [{"mode": "direct", "tolerance_deg": "", "seconds_per_frame": direct_s,
              "speedup_vs_direct": 1.0, "mean_rms_vs_direct": 0.0, "max_rms_vs_direct": 0.0,
              "updates": ""}]
    sweep_rows = []
    for t in tolerances:
        row = {"mode": "dynamic", "tolerance_deg": t,
               "seconds_per_frame": float(np.mean(seconds[t])),
               "speedup_vs_direct": direct_s / float(np.mean(seconds[t])),
               "mean_rms_vs_direct": float(np.mean(errors[t])),
               "max_rms_vs_direct": float(np.max(errors[t])), "updates": updates[t]}
        sweep_rows.append(row)
        if t == 0.125:
            modes.append(row)
    pool = bench_pool(pool_clouds, size)
    return {"modes": modes, "sweep": sweep_rows, "pool": pool,
            "renderer": renderer_info(ctx)["renderer"], "frames": frames, "clouds": clouds,
            "particles_per_cloud": particles, "size": list(size),
            "not_measured": [m for m in ("atlas",) if m not in MODES]}


def _timed(renderer: FlyRenderer, view, mode: str) -> tuple[np.ndarray, float, FrameStats]:
    started = time.perf_counter()
    stats = renderer.render(view, mode)
    renderer.target.finish()
    spent = time.perf_counter() - started
    return renderer.read(), spent, stats


def bench_pool(count: int, size: tuple[int, int], frames: int = 24) -> dict:
    """A flight over `count` small clouds: textures made and the pool's peak texels, against
    one screen/2-sized texture per cloud (what no pool and no culling would hold)."""
    ctx = shared_context()
    field = flight_field(count, 40, seed=11)
    lits = [shade(ctx, c, [sun()], ModelParams()).lit for c in field]
    renderer = FlyRenderer(ctx, field, [sun()], lits, ModelParams(), *size, 0.125)
    try:
        peak_out = 0
        for view in generated_views("orbit", renderer.bounds, frames, *size, 60.0):
            renderer.render(view, "dynamic")
            peak_out = max(peak_out, renderer.pool.out)
        half = 1 << (max(size) // 2 - 1).bit_length()
        return {"clouds": count, "frames": frames, "textures_made": renderer.pool.made,
                "peak_checked_out": peak_out, "peak_texels": renderer.pool.peak_texels,
                "peak_mib": renderer.pool.peak_texels * 16 / 2**20,
                "unpooled_mib": count * half * half * 16 / 2**20}
    finally:
        renderer.release()


def format_flight_table(result: dict) -> str:
    lines = [f"flight: {result['clouds']} clouds × {result['particles_per_cloud']} particles, "
             f"{result['frames']} frames at {result['size'][0]}x{result['size'][1]} on "
             f"{result['renderer']} (ratios within this run)",
             f"{'mode':8} {'tol°':>7} {'s/frame':>9} {'speedup':>8} {'mean rms':>9} "
             f"{'max rms':>9} {'updates':>8}"]
    for row in result["modes"] + [dict(r, mode="sweep") for r in result["sweep"]]:
        tol = f"{row['tolerance_deg']:g}" if row["tolerance_deg"] != "" else "-"
        lines.append(f"{row['mode']:8} {tol:>7} {row['seconds_per_frame']:9.4f} "
                     f"{row['speedup_vs_direct']:8.1f} {row['mean_rms_vs_direct']:9.5f} "
                     f"{row['max_rms_vs_direct']:9.5f} {row['updates']!s:>8}")
    pool = result["pool"]
    lines.append(f"pool on {pool['clouds']} clouds: {pool['textures_made']} textures made, "
                 f"peak {pool['peak_mib']:.1f} MiB (one screen/2 texture each: "
                 f"{pool['unpooled_mib']:.0f} MiB)")
    lines.append("not measured: " + ", ".join(result["not_measured"]))
    return "\n".join(lines)


def write_flight_chart(result: dict, path: Path) -> Path | None:
    """Error against time per frame for each tolerance, direct as a vertical line."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    rows = result["sweep"]
    ax.plot([r["seconds_per_frame"] for r in rows], [r["mean_rms_vs_direct"] for r in rows],
            "o-", label="dynamic (mean rms)")
    for r in rows:
        ax.annotate(f"{r['tolerance_deg']:g}°", (r["seconds_per_frame"],
                                                 r["mean_rms_vs_direct"]), fontsize=8)
    ax.axvline(result["modes"][0]["seconds_per_frame"], color="grey", ls="--", label="direct")
    ax.set_xscale("log")
    ax.set_xlabel("seconds per frame")
    ax.set_ylabel("rms vs direct (premultiplied RGBA)")
    ax.set_title(f"flight, {result['clouds']} clouds, {result['size'][0]}x{result['size'][1]}",
                 fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path
