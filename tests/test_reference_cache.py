"""benchmarks/render_references.py: references are cached by a hash of their inputs."""

from __future__ import annotations

import numpy as np

from cloudbake.reference import cache as refs
from cloudbake.scene import Cloud, default_sun
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import frame_up

FRONT = np.array([0.0, 0.0, 1.0])


def tiny_inputs():
    cloud = Cloud.from_arrays("c", [[0.0, 0.0, 0.0], [0.7, 0.2, 0.0]], [1.0, 0.5])
    return cloud, [default_sun()], ModelParams(), FRONT, frame_up(FRONT), 8, 4


def test_second_call_reads_the_cache_and_returns_the_same_pixels(mitsuba, tmp_path,
                                                                 monkeypatch):
    first = refs.load_or_render(*tiny_inputs(), cache_dir=tmp_path, resolution=16)
    files = sorted(tmp_path.iterdir())
    assert [f.suffix for f in files] == [".exr"]

    def no_render(*args, **kwargs):
        raise AssertionError("rendered although the reference was cached")

    monkeypatch.setattr(refs, "path_traced_image", no_render)
    again = refs.load_or_render(*tiny_inputs(), cache_dir=tmp_path, resolution=16)
    assert again.shape == (8, 8, 4) and again.dtype == np.float32
    assert np.array_equal(again, first)


def test_cached_files_are_byte_identical_for_identical_inputs(mitsuba, tmp_path):
    a = refs.cache_path(*tiny_inputs(), cache_dir=tmp_path / "a", resolution=16)
    b = refs.cache_path(*tiny_inputs(), cache_dir=tmp_path / "b", resolution=16)
    refs.load_or_render(*tiny_inputs(), cache_dir=tmp_path / "a", resolution=16)
    refs.load_or_render(*tiny_inputs(), cache_dir=tmp_path / "b", resolution=16)
    assert a.read_bytes() == b.read_bytes()


def test_every_input_changes_the_key():
    cloud, lights, params, direction, up, size, spp = tiny_inputs()
    base = refs.cache_key(cloud, lights, params, direction, up, size, spp, phase="hg")
    moved = Cloud.from_arrays("c", cloud.positions + 1e-9, cloud.radii)
    variants = [
        refs.cache_key(moved, lights, params, direction, up, size, spp, phase="hg"),
        refs.cache_key(cloud, [], params, direction, up, size, spp, phase="hg"),
        refs.cache_key(cloud, lights, ModelParams(albedo=0.8), direction, up, size, spp,
                       phase="hg"),
        refs.cache_key(cloud, lights, params, -direction, up, size, spp, phase="hg"),
        refs.cache_key(cloud, lights, params, direction, up, size + 1, spp, phase="hg"),
        refs.cache_key(cloud, lights, params, direction, up, size, spp + 1, phase="hg"),
        refs.cache_key(cloud, lights, params, direction, up, size, spp, phase="isotropic"),
    ]
    assert base == refs.cache_key(cloud, lights, params, direction, up, size, spp, phase="hg")
    assert len({base, *variants}) == len(variants) + 1


def test_reference_cloud_is_deterministic_and_fits_the_brief():
    a, b = refs.reference_cloud(), refs.reference_cloud()
    assert len(a) == 300
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.radii, b.radii)
    assert np.all(a.radii > 0)
