"""A bake's atlas.png made from the GL's texels (atlas/gl_pixels.py, atlas/png_file.py) has the
pixels of the one numpy's png_pixels makes (the oracle: the same bake with the GL texels turned
off), and every other file its bytes, with auto and given exposure, both alpha modes, an odd
tile, several deflate strips; supersampled and packed bakes use numpy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

import cloudbake.bake as bake_module
from cloudbake.atlas.images import read_image

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _texels(path: Path) -> np.ndarray:
    return np.rint(read_image(path) * 255).astype(np.uint8)


def _bake(out: Path, source: str, options: list[str]) -> dict[str, bytes]:
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / source), "-o", str(out), "-q",
                                      *options])
    assert result.exit_code == 0, result.output
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
            if p.is_file() and p.name != "report.json"}


@pytest.mark.parametrize(("source", "options"), [
    ("two_lights.usda", ["--frames", "3", "--tile", "64"]),  # auto exposure below 1
    ("cumulus.usda", ["--frames", "3", "--tile", "105", "--exposure", "0.7",
                      "--alpha", "premultiplied"]),
])
def test_gl_texels_give_the_bytes_of_numpys(tmp_path, monkeypatch, source, options):
    made = []
    gl_png_pixels = bake_module.gl_png_pixels
    monkeypatch.setattr(bake_module, "gl_png_pixels",
                        lambda *args, **kw: made.append(1) or gl_png_pixels(*args, **kw))
    on_gl = _bake(tmp_path / "gl", source, options)
    assert made, "the bake did not make atlas.png's texels on the GL"
    # The oracle: no texels from the GL, so the writer makes them with numpy's png_pixels.
    monkeypatch.setattr(bake_module, "gl_png_pixels", lambda *args, **kw: None)
    on_host = _bake(tmp_path / "numpy", source, options)
    assert len(made) == sum(name.endswith("atlas.png") for name in on_gl)
    assert on_gl.keys() == on_host.keys() and any(n.endswith("atlas.png") for n in on_gl)
    for name in on_gl:
        if name.endswith("atlas.png"):  # a different deflate stream, the same texels
            assert np.array_equal(_texels(tmp_path / "gl" / name),
                                  _texels(tmp_path / "numpy" / name)), name
        else:
            assert on_gl[name] == on_host[name], name


@pytest.mark.parametrize("options", [["--supersample", "2"], ["--pack"]])
def test_supersampled_and_packed_bakes_make_their_texels_in_numpy(tmp_path, monkeypatch,
                                                                   options):
    made = []
    monkeypatch.setattr(bake_module, "gl_png_pixels", lambda *args, **kw: made.append(1))
    files = _bake(tmp_path / "b", "two_lights.usda", ["--frames", "2", "--tile", "32", *options])
    assert not made and any(name.endswith("atlas.png") for name in files)
