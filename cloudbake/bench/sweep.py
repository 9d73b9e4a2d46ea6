"""What the speed–accuracy sweep measures (its settings and plans) and what it returns.

cloudbake/bench/accuracy.py runs a SweepPlan; bench/run.py and bench/chart.py read the
SweepResult.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from cloudbake.shading.model import ModelParams

#: CSV columns, in order. Errors are empty where a reference does not apply to a stage.
COLUMNS = (
    "stage", "knob", "setting", "method", "light_buffer", "slices", "frames", "tile",
    "supersample", "timed", "seconds", "time_ratio",
    "light_rel_rms", "light_max_rel_same_L",
    "recon_rel_rms", "frame_rel_rms", "alpha_mean_abs", "alpha_max_abs",
    "radiance_seconds", "radiance_rel_rms", "radiance_rel_rms_scaled",
    "radiance_rel_rms_view_scaled", "exposure_scale",
    "pt_alpha_mean_abs", "pt_alpha_max_abs",
    "held_out_rel_rms", "held_out_flip", "alpha_rel_rms",
)


@dataclass(frozen=True)
class LightSetting:
    """One light-pass setting: method, light-buffer size L, and K for `slices`."""

    method: str
    light_buffer: int
    slices: int | None = None

    @property
    def label(self) -> str:
        k = f" K{self.slices}" if self.method == "slices" else ""
        return f"{self.method}{k} L{self.light_buffer}"


@dataclass(frozen=True)
class BakeSetting:
    """One bake setting: an N × N hemi-octahedral grid of `tile` px cells, supersampled k×."""

    frames: int
    tile: int
    supersample: int = 1

    @property
    def label(self) -> str:
        return f"N{self.frames} t{self.tile}" + (f" ss{self.supersample}"
                                                  if self.supersample > 1 else "")


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep measures: settings per knob, cloud, views and reference resolutions."""

    name: str
    light: tuple[tuple[str, LightSetting], ...]  #: (knob, setting)
    bake: tuple[tuple[str, BakeSetting], ...]  #: (knob, setting); the first is the base
    particles: int = 2000
    seed: int = 0
    views: int = 24  #: random view directions judging each bake
    display: int = 256  #: px across an impostor as shown (reconstruction vs direct)
    oracle_light_buffer: int = 1024
    #: Frame counts baked again with the depth map and judged with parallax (bench/parallax.py),
    #: at this tile (the frames knob's rows of the same N and tile are the plain ones).
    parallax: tuple[int, ...] = ()
    parallax_tile: int = 128
    repeats: int = 3  #: each time is the best of this many runs
    radiance: bool = True
    #: Every model cross-validated by cloud on the committed references (bench/crossval_report.py).
    held_out: bool = False
    #: Model options judged by the path tracer too, at light_base(plan).
    models: tuple[tuple[str, ModelParams], ...] = (
        ("harris, phase HG g0.85", ModelParams(phase="henyey-greenstein", g=0.85)),
        ("calibrated", ModelParams.named("calibrated")),
    )


def _light_knobs(sizes: Sequence[int], slices: Sequence[int], base: int) -> tuple:
    rows = [("light buffer", LightSetting("exact", size)) for size in sizes]
    rows += [("slices K", LightSetting("slices", base, k)) for k in slices]
    return tuple(rows + [("method", LightSetting("readback", base))])


def _bake_knobs(base: BakeSetting, frames: Sequence[int], tiles: Sequence[int],
                supersample: Sequence[int]) -> tuple:
    rows = [("frames", BakeSetting(n, base.tile)) for n in frames]
    rows += [("tile", BakeSetting(base.frames, t)) for t in tiles if t != base.tile]
    rows += [("supersample", BakeSetting(base.frames, base.tile, k)) for k in supersample
             if k != 1]
    ordered = sorted(rows, key=lambda r: r[1] != base)  # the base first, else as listed
    return tuple(ordered)


FULL = SweepPlan(
    "full",
    light=_light_knobs((16, 32, 64, 128, 256, 512), (2, 4, 8, 16, 32, 64), 256),
    bake=_bake_knobs(BakeSetting(8, 128), (4, 6, 8, 12, 16, 24), (32, 64, 128, 256), (1, 2, 4)),
    models=(
        ("harris, phase HG g0.85", ModelParams(phase="henyey-greenstein", g=0.85)),
        ("harris, isotropic", ModelParams(phase="isotropic")),
        ("harris, ambient 0", ModelParams(ambient=0.0)),
        ("calibrated", ModelParams.named("calibrated")),
    ),
    repeats=5,  # best of 5: steadier on a shared machine
    held_out=True,
    parallax=(4, 8, 16, 24),
)
QUICK = SweepPlan(
    "quick",
    light=_light_knobs((32, 128, 256), (4, 16), 256),
    bake=_bake_knobs(BakeSetting(8, 64), (4, 8, 16), (32, 64, 128), (1, 2)),
    views=8,
    repeats=2,
    parallax=(4, 8, 16),
    parallax_tile=64,
)


RADIANCE_NOTE = (
    "radiance: the eye pass of benchmarks/render_references.py's cloud (4 views, 64 px, ss4) "
    "vs Mitsuba 3 volpath of its voxelised kernels (HG g = 0.85, albedo 0.9, default sun, no "
    "sky), relative RMS per view after one least-squares exposure per setting")


def best_of(repeats: int, run: Callable[[], object]) -> tuple[object, float]:
    """(run's result, its best seconds over `repeats` runs)."""
    best, result = np.inf, None
    for _ in range(max(1, repeats)):
        started = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - started)
    return result, best


def sweep_row(stage: str, knob: str, setting: str, timed: str, seconds: float, **values) -> dict:
    """One row: COLUMNS, None where a value does not apply."""
    row = dict.fromkeys(COLUMNS)
    row.update(stage=stage, knob=knob, setting=setting, timed=timed, seconds=seconds, **values)
    return row


def light_base(plan: SweepPlan) -> LightSetting:
    """The setting light-pass times are compared with: exact at the default L (else the first)."""
    default = LightSetting("exact", ModelParams().light_buffer)
    settings = [setting for _, setting in plan.light]
    return default if default in settings else settings[0]


@dataclass
class SweepResult:
    rows: list[dict]  #: one per setting, keys COLUMNS (None where not applicable)
    notes: list[str] = field(default_factory=list)  #: what each error is against; what's missing
    plan: SweepPlan | None = None


def view_directions(count: int, seed: int) -> np.ndarray:
    """(count, 3) seeded random unit directions over the upper hemisphere (the baked domain)."""
    d = np.random.default_rng(seed).normal(size=(count, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d[:, 1] = np.abs(d[:, 1])
    return d


def frame_sample(frames: np.ndarray, count: int, seed: int) -> np.ndarray:
    """(≤ count, 3) frame directions drawn without replacement (seeded) from (rows, cols, 3)."""
    flat = frames.reshape(-1, 3)
    pick = np.random.default_rng(seed).choice(len(flat), min(count, len(flat)), replace=False)
    return flat[np.sort(pick)]
