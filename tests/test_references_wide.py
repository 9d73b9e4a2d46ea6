"""The wide reference set (cloudbake/reference/wide.py) and its committed views.

The definition and the committed images are checked without Mitsuba; the renderer's resume
is checked with it (skipped, with the reason, where the `reference` extra is missing).
"""

from __future__ import annotations

import importlib.util
import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from cloudbake.bench.radiance import EVAL_DOWNSAMPLE
from cloudbake.reference import wide_render
from cloudbake.reference.density import resolution_for, voxelize
from cloudbake.reference.suite_render import cloud_digest, noise_of
from cloudbake.reference.wide import (
    CHARACTERS,
    CLOUDS,
    EVAL_FACTOR,
    FOLDS,
    NOISE_LIMIT,
    VIEWS,
    fold_of,
    wide_cloud,
    wide_views,
)
from cloudbake.reference.wide_render import read_wide
from cloudbake.shading.model import ModelParams

WIDE = Path(__file__).resolve().parent / "references_wide"
MiB = 1024 * 1024


def _extent(cloud) -> float:
    hi = (cloud.positions + cloud.radii[:, None]).max(axis=0)
    lo = (cloud.positions - cloud.radii[:, None]).min(axis=0)
    return float((hi - lo).max())


def test_the_definition_is_wide_and_real_scale():
    clouds = {c.name: c.build() for c in CLOUDS}
    assert len(clouds) >= 16
    characters = Counter(c.character for c in CLOUDS)
    assert set(characters) == set(CHARACTERS) and len(characters) >= 5
    for name, cloud in clouds.items():
        assert 300 <= len(cloud) <= 5000, name
        # Real scales: 100 m to 2 km across (puff radii included, 2.3 km at most).
        assert 100.0 <= _extent(cloud) <= 2300.0, name
    elevations = [e for c in CLOUDS for e, _ in c.suns]
    assert min(elevations) <= 5.0 and max(elevations) >= 85.0
    views = wide_views()
    assert len(views) >= 160
    assert {v.view for v in views} == set(VIEWS)
    assert len({v.label for v in views}) == len(views)
    assert sorted(v.number for v in views) == list(range(len(views)))
    # The first views rendered cover every cloud.
    assert {v.cloud for v in views[:len(CLOUDS)]} == set(clouds)


def test_the_definition_is_deterministic():
    first = [cloud_digest(c.build()) for c in CLOUDS]
    assert first == [cloud_digest(c.build()) for c in CLOUDS]
    assert len(set(first)) == len(first)


def test_folds_are_by_cloud_and_mix_characters():
    folds = fold_of()
    assert set(folds) == {c.name for c in CLOUDS} and set(folds.values()) == set(range(FOLDS))
    by_fold = {f: [c for c in CLOUDS if folds[c.name] == f] for f in range(FOLDS)}
    for members in by_fold.values():
        assert len(members) == len(CLOUDS) // FOLDS
        assert len({c.character for c in members}) >= 3
    assert fold_of() == folds


def test_a_noisy_view_gets_the_spp_its_noise_asks_for():
    aim = wide_render.AIM
    # Twice the aim needs 4× the samples; the cap bounds it; the result is whole 256s.
    assert wide_render.escalated_spp(1024, 2.0 * aim) == 4096
    assert wide_render.escalated_spp(1000, 1.01 * aim) % 256 == 0
    assert wide_render.escalated_spp(1000, 1.01 * aim) >= 1000 * 1.01 ** 2
    assert wide_render.escalated_spp(4096, 10.0 * aim) == wide_render.SPP_CAP


def test_the_evaluation_size_is_the_radiance_measure_s():
    assert EVAL_FACTOR == EVAL_DOWNSAMPLE


@pytest.mark.skipif(not (WIDE / "index.json").exists(), reason="no wide views committed yet")
def test_the_committed_views_are_whole_and_within_their_noise():
    index, views = read_wide(WIDE)
    assert index["command"].startswith("PYTHONPATH=. nice -n 19 python benchmarks/render_wide.py")
    assert sum(p.stat().st_size for p in WIDE.iterdir()) < 6 * MiB
    assert not list(WIDE.glob("*.partial*"))
    for name, record in index["clouds"].items():
        assert record == wide_render.cloud_record(name), name
    defined = {v.label: v for v in wide_views()}
    for record, image, (a, b) in views:
        view = defined[record["label"]]
        np.testing.assert_allclose(record["direction"], view.direction)
        assert image.shape == (index["size"], index["size"], 4)
        assert np.isfinite(image).all() and image[..., 3].max() > 0.02, record["label"]
        assert record["noise_rel_rms_eval"] <= NOISE_LIMIT
        # The recorded noise is the two committed streams' (re-measured from the half floats).
        again = noise_of(a, b, EVAL_FACTOR) / math.sqrt(2.0)
        assert again == pytest.approx(record["noise_rel_rms_eval"], abs=0.002), record["label"]
    for record in index["dropped"]:
        assert record["why"] and record["noise_rel_rms_eval"] > NOISE_LIMIT
    labels = [r["label"] for r in index["views"] + index["dropped"]]
    assert len(labels) == len(set(labels))


@pytest.mark.skipif(importlib.util.find_spec("mitsuba") is None,
                    reason="mitsuba is not installed (pip install cloudbake[reference])")
def test_the_renderer_resumes_where_it_stopped(tmp_path, monkeypatch):
    """Two runs of one view each give the first two views of the order, the first untouched;
    a stage left by a stopped run is cleared."""
    monkeypatch.setattr(wide_render, "FIRST_SPP", dict.fromkeys(VIEWS, 4))
    monkeypatch.setattr(wide_render, "NOISE_LIMIT", 10.0)
    index = wide_render.render_wide(tmp_path, "test", limit=1, log=lambda _: None)
    first = index["views"][0]
    assert first["label"] == wide_views()[0].label
    before = {p.name: p.read_bytes() for p in tmp_path.glob("*.exr")}
    (tmp_path / "stale.partial.exr").write_bytes(b"half")
    index = wide_render.render_wide(tmp_path, "test", limit=1, log=lambda _: None)
    assert [r["label"] for r in index["views"]] == [v.label for v in wide_views()[:2]]
    assert all((tmp_path / n).read_bytes() == data for n, data in before.items())
    assert not list(tmp_path.glob("*.partial*"))
    assert json.loads((tmp_path / "index.json").read_text()) == index


@pytest.mark.skipif(importlib.util.find_spec("mitsuba") is None,
                    reason="mitsuba is not installed (pip install cloudbake[reference])")
def test_a_stopped_view_resumes_from_its_finished_chunks(tmp_path, monkeypatch):
    """A view's renders are chunks cached as they finish: run again with one chunk lost (a
    stop in the middle of it), only that chunk is rendered, and the streams are bit for bit
    an uninterrupted run's; the record lists every chunk's seed."""
    monkeypatch.setattr(wide_render, "FIRST_SPP", dict.fromkeys(VIEWS, 8))
    monkeypatch.setattr(wide_render, "CHUNK_SPP", 4)
    monkeypatch.setattr(wide_render, "NOISE_LIMIT", 10.0)
    view = wide_views()[0]
    cloud = wide_cloud(view.cloud).build()
    grid = voxelize(cloud, ModelParams(), resolution_for(cloud))
    calls = []
    render = wide_render._render
    monkeypatch.setattr(wide_render, "_render",
                        lambda *args: calls.append(args[1:3]) or render(*args))
    work = tmp_path / "work"
    chunks = wide_render.Chunks(view, "digest", grid, work)
    record, streams = wide_render.render_view(view, grid, lambda _: None, chunks)
    assert len(calls) == 4 and sorted(p.name for p in work.iterdir()) == sorted(
        f"{view.label}-digest-s{seed}-4spp.exr" for seeds in record["seeds"] for seed in seeds)
    assert record["seeds"] == [[2 * view.number, 2 * view.number + 1000],
                               [2 * view.number + 1, 2 * view.number + 1001]]
    lost = work / f"{view.label}-digest-s{2 * view.number + 1001}-4spp.exr"
    lost.unlink()
    calls.clear()
    again, streams_again = wide_render.render_view(view, grid, lambda _: None, chunks)
    assert calls == [(4, 2 * view.number + 1001)]
    for a, b in zip(streams, streams_again, strict=True):
        np.testing.assert_array_equal(a, b)
    _, uncached = wide_render.render_view(view, grid, lambda _: None)  # no work folder
    for a, b in zip(streams, uncached, strict=True):
        np.testing.assert_array_equal(a, b)
    chunks.clear()
    assert not list(work.iterdir())
