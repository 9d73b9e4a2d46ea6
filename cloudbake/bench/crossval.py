"""Cross-validation by cloud over both committed reference sets, and its three error measures.

The views are those of tests/references (reference/suite.py) and every finished view of
tests/references_wide (reference/wide.py). Each cloud has a character (CHARACTERS of wide.py)
and lies in one of FOLDS folds: the clouds, ordered by character (wide ones first within a
character, then by name), are dealt round the folds in turn, so every fold holds a mix of
characters. A model's constants are fitted on the other folds (bench/crossval_fit.py) and
judged on the fold's clouds, per view:

- rel_rms: relative RMS as baked, ‖C − R‖ / ‖R‖ at the evaluation size (bench/radiance.py);
- flip: mean HDR-FLIP (bench/radiance.py);
- pattern: relative RMS with the one exposure k per view that minimises it,
  min_k ‖kC − R‖ / ‖R‖ = √(1 − (C·R)² / (‖C‖²‖R‖²)) (least squares in k): the error of the
  pattern of light across the cloud, not of its level;
- brightness (a diagnosis, not a figure): ΣC / ΣR, the model's total light over the
  reference's (its median in the breakdowns).

A fold's figure is √(mean e²) over its views (rel_rms, pattern) or the mean (flip); the
figures quoted are the means over folds.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from cloudbake.atlas.images import downsample
from cloudbake.bench.radiance import (
    EVAL_DOWNSAMPLE,
    SUITE,
    Group,
    hdr_flip,
    model_images,
    relative_rms,
)
from cloudbake.reference.suite import suite_cloud, sun_light
from cloudbake.reference.suite_render import SuiteImage, SuiteView, cloud_digest, read_suite
from cloudbake.reference.wide import CHARACTERS, FOLDS, elevation_band, wide_cloud, wide_sun
from cloudbake.reference.wide_render import read_wide
from cloudbake.shading.model import ModelParams

WIDE = SUITE.parent / "references_wide"
#: The older set's clouds by character, and its suns' elevations.
OLD_CHARACTER = {"cumulus": "generator", "stratus": "generator", "field_member": "generator",
                 "tower": "dense", "heap": "dense", "wisp": "thin"}
OLD_ELEVATION = {"sun35": 35.0, "sun65": 65.0}
MEASURES = ("rel_rms", "flip", "pattern")


@dataclass(frozen=True)
class CVSet:
    """The views cross-validation uses, grouped for rendering, and what was left out."""

    groups: list[Group]  #: each view's record has cloud, character, fold, band, view
    folds: dict[str, int]  #: cloud → fold
    notes: list[str]  #: why a cloud or view was not used

    @property
    def views(self) -> list[SuiteImage]:
        return [v for g in self.groups for v in g.views]


def assign_folds(characters: dict[str, str], wide: set[str]) -> dict[str, int]:
    """{cloud: fold}: by character (CHARACTERS order), wide clouds first, dealt round FOLDS."""
    ordered = sorted(characters, key=lambda c: (CHARACTERS.index(characters[c]),
                                                c not in wide, c))
    return {name: i % FOLDS for i, name in enumerate(ordered)}


def _tagged(item: SuiteImage, **tags) -> SuiteImage:
    return replace(item, record={**item.record, **tags})


def _old_groups(folder: Path, notes: list[str]) -> dict[tuple[str, str], list[SuiteImage]]:
    index, images = read_suite(folder)
    out: dict[tuple[str, str], list[SuiteImage]] = {}
    for name in OLD_CHARACTER:
        if cloud_digest(suite_cloud(name)) != index["clouds"][name]["digest"]:
            notes.append(f"{folder.name}/{name}: left out, the cloud built here differs from "
                         "the one rendered (digest)")
    for item in images:
        name = item.view.cloud
        if any(n.startswith(f"{folder.name}/{name}:") for n in notes):
            continue
        elevation = OLD_ELEVATION[item.view.sun]
        out.setdefault((name, item.view.sun), []).append(_tagged(
            item, character=OLD_CHARACTER[name], band=elevation_band(elevation),
            elevation=elevation))
    return out


def _wide_groups(folder: Path, notes: list[str]) -> dict[tuple[str, str], list[SuiteImage]]:
    if not (folder / "index.json").exists():
        notes.append(f"{folder.name}: no index.json, no wide views")
        return {}
    index, views = read_wide(folder)
    bad = {n for n, c in index["clouds"].items()
           if cloud_digest(wide_cloud(n).build()) != c["digest"]}
    notes.extend(f"{folder.name}/{n}: left out, the cloud built here differs from the one "
                 "rendered (digest)" for n in sorted(bad))
    notes.extend(f"{folder.name}/{r['label']}: dropped by the renderer ({r['why']})"
                 for r in index["dropped"])
    out: dict[tuple[str, str], list[SuiteImage]] = {}
    for record, image, _ in views:
        if record["cloud"] in bad:
            continue
        view = SuiteView(record["cloud"], f"sun{record['sun']}", record["view"],
                         np.asarray(record["direction"]), np.asarray(record["up"]))
        out.setdefault((record["cloud"], view.sun), []).append(
            SuiteImage(view, image.astype(np.float32), record))
    return out


def _only(groups: dict, labels: set[str]) -> dict:
    kept = {key: [v for v in views if v.view.label in labels] for key, views in groups.items()}
    return {key: views for key, views in kept.items() if views}


def cv_set(old: Path = SUITE, wide: Path = WIDE, labels: list[str] | None = None) -> CVSet:
    """Both sets' usable views (only `labels` if given: ValueError if one is missing), tagged
    with character, band and fold, grouped by (cloud, sun)."""
    notes: list[str] = []
    old_groups, wide_groups = _old_groups(old, notes), _wide_groups(wide, notes)
    if labels is not None:
        old_groups, wide_groups = _only(old_groups, set(labels)), _only(wide_groups, set(labels))
        found = {v.view.label for views in (*old_groups.values(), *wide_groups.values())
                 for v in views}
        if missing := sorted(set(labels) - found):
            raise ValueError(f"{len(missing)} views recorded are not in the sets: "
                             f"{', '.join(missing[:5])}")
    characters = {c: OLD_CHARACTER[c] for c, _ in old_groups}
    characters.update({c: wide_cloud(c).character for c, _ in wide_groups})
    folds = assign_folds(characters, {c for c, _ in wide_groups})
    groups = []
    for (name, sun), views in {**old_groups, **wide_groups}.items():
        if (name, sun) in wide_groups:
            cloud, light = wide_cloud(name).build(), wide_sun(name, int(sun[3:]))
        else:
            cloud, light = suite_cloud(name), sun_light(sun)
        views = [_tagged(v, fold=folds[name], set="wide" if (name, sun) in wide_groups
                         else "old") for v in views]
        groups.append(Group(cloud, light, views))
    return CVSet(groups, folds, notes)


def pattern_rms(image: np.ndarray, reference: np.ndarray) -> float:
    """min_k ‖kC − R‖ / ‖R‖ over RGB at the evaluation size (the module docstring)."""
    c = downsample(np.asarray(image, np.float64)[..., :3], EVAL_DOWNSAMPLE).ravel()
    r = downsample(np.asarray(reference, np.float64)[..., :3], EVAL_DOWNSAMPLE).ravel()
    cc, rr, cr = c @ c, r @ r, c @ r
    if cc <= 0.0:
        return 1.0  # a black image: no exposure helps
    return float(np.sqrt(max(0.0, 1.0 - cr * cr / (cc * rr))))


#: The pixels contrast_slope fits: those whose reference luminance is above this share of the
#: view's brightest (the cloud, not its faint fringe or the empty sky).
LIT_SHARE = 0.05


def contrast_slope(image: np.ndarray, reference: np.ndarray) -> float | None:
    """The least-squares slope of log luminance of `image` on log luminance of `reference`
    over the reference's lit pixels (LIT_SHARE) at the evaluation size: 1 where the model's
    light falls from the cloud's bright parts to its dim ones as the reference's does (at any
    exposure), below 1 where it falls too little (a flat light: dim parts too bright, bright
    ones too dark), above 1 too much. None where fewer than 8 pixels are lit, or the model
    leaves one of them black."""
    c = downsample(np.asarray(image, np.float64)[..., :3], EVAL_DOWNSAMPLE).mean(axis=-1)
    r = downsample(np.asarray(reference, np.float64)[..., :3], EVAL_DOWNSAMPLE).mean(axis=-1)
    lit = r > LIT_SHARE * r.max() if r.max() > 0.0 else np.zeros(r.shape, bool)
    if lit.sum() < 8 or np.any(c[lit] <= 0.0):
        return None
    x, y = np.log(r[lit]), np.log(c[lit])
    x = x - x.mean()
    return float(x @ (y - y.mean()) / (x @ x)) if x @ x > 0.0 else None


def view_errors(image: np.ndarray, reference: np.ndarray, flip: bool = True) -> dict:
    """The three measures of one view (flip None unless `flip`)."""
    total = float(np.asarray(reference, np.float64)[..., :3].sum())
    return {"rel_rms": relative_rms(image, reference), "pattern": pattern_rms(image, reference),
            "flip": hdr_flip(image, reference) if flip else None,
            "brightness": float(np.asarray(image, np.float64)[..., :3].sum()) / total
            if total > 0 else None}


def _pool(rows: list[dict]) -> dict:
    flips = [r["flip"] for r in rows if r["flip"] is not None]
    return {"views": len(rows),
            "rel_rms": float(np.sqrt(np.mean([r["rel_rms"] ** 2 for r in rows]))),
            "pattern": float(np.sqrt(np.mean([r["pattern"] ** 2 for r in rows]))),
            "flip": float(np.mean(flips)) if flips else None,
            "brightness": float(np.median([r["brightness"] for r in rows
                                           if r.get("brightness") is not None] or [np.nan]))}


def fold_means(rows: list[dict]) -> list[dict]:
    """Per model: each measure pooled per fold, then the mean over folds; views and folds."""
    out = []
    for model in dict.fromkeys(r["model"] for r in rows):
        mine = [r for r in rows if r["model"] == model]
        per_fold = [_pool([r for r in mine if r["fold"] == f])
                    for f in sorted({r["fold"] for r in mine})]
        entry = {"model": model, "views": len(mine), "folds": len(per_fold)}
        for m in MEASURES:
            values = [p[m] for p in per_fold if p[m] is not None]
            entry[m] = float(np.mean(values)) if values else None
        out.append(entry)
    return out


def breakdown(rows: list[dict], key: str) -> list[dict]:
    """Per model and value of `key` (view, character, band): the held-out views pooled."""
    out = []
    for model in dict.fromkeys(r["model"] for r in rows):
        mine = [r for r in rows if r["model"] == model]
        for value in sorted({r[key] for r in mine}):
            out.append({"model": model, key: value,
                        **_pool([r for r in mine if r[key] == value])})
    return out


def contrast_breakdown(rows: list[dict], key: str) -> list[dict]:
    """Per model and value of `key`: the median and quartiles of the rows' contrast_slope
    (held_out_rows(…, contrast=True)), over the views that have one."""
    out = []
    for model in dict.fromkeys(r["model"] for r in rows):
        for value in sorted({r[key] for r in rows if r["model"] == model}):
            slopes = [r["contrast"] for r in rows if r["model"] == model and r[key] == value
                      and r.get("contrast") is not None]
            if slopes:
                q1, median, q3 = np.percentile(slopes, [25, 50, 75])
                out.append({"model": model, key: value, "views": len(slopes),
                            "median": float(median), "q1": float(q1), "q3": float(q3)})
    return out


def fold_params(model: str, entry: dict) -> ModelParams:
    """The parameters of a fitted entry: `model`'s (harris, calibrated, octaves) with it."""
    return ModelParams.named(model, **entry)


def held_out_rows(ctx, cvset: CVSet, fitted: dict[str, dict[int, dict]],
                  flip: bool = True, contrast: bool = False) -> list[dict]:
    """One row per (model, view): each view rendered with its own fold's constants, and the
    light-pass seconds of its (cloud, sun) group; with `contrast`, its contrast_slope too.

    fitted: {name: {fold: {"model": harris | calibrated | octaves, "params": entry}}}.
    """
    rows = []
    for name, per_fold in fitted.items():
        for group in cvset.groups:
            fold = group.views[0].record["fold"]
            chosen = per_fold[fold]
            images, seconds = model_images(ctx, group, fold_params(chosen["model"],
                                                                   chosen["params"]))
            for item, image in zip(group.views, images, strict=True):
                r = item.record
                rows.append({"model": name, "view_label": item.view.label,
                             "set": r["set"], "fold": fold, "cloud": item.view.cloud,
                             "character": r["character"], "view": item.view.view,
                             "band": r["band"],
                             "group": (r["set"], item.view.cloud, item.view.sun),
                             "light_seconds": seconds, **view_errors(image, item.image, flip),
                             **({"contrast": contrast_slope(image, item.image)}
                                if contrast else {})})
    return rows
