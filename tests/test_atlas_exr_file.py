"""atlas.exr through OpenEXR's writer (atlas/exr_file.py): the pixels of OpenImageIO's writer
(the oracle: an EXR written by OIIO from the same halves), read back by OIIO and OpenEXR; bytes
that depend on neither the run nor the thread count; a bad path is one clear error; a bake
without EXR never imports OpenEXR."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import OpenEXR
import OpenImageIO as oiio
import pytest

from cloudbake.atlas.exr_file import write_half_exr
from cloudbake.atlas.images import read_image, write_exr
from cloudbake.errors import CloudbakeError

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _halves(h: int = 97, w: int = 61) -> np.ndarray:
    rng = np.random.default_rng(9)
    alpha = rng.random((h, w, 1)) * (rng.random((h, w, 1)) < 0.4)
    return np.concatenate([rng.random((h, w, 3)) * 3 * alpha, alpha], -1).astype(np.float16)


def _oiio_exr(path, pixels: np.ndarray) -> None:
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], 4, "half")
    spec.attribute("compression", "zip")
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec) and out.write_image(pixels)
    out.close()


def test_pixels_are_oiios_and_both_libraries_read_them(tmp_path):
    halves = _halves()
    write_half_exr(tmp_path / "ours.exr", halves[::-1][::-1])
    _oiio_exr(tmp_path / "oiio.exr", halves)
    ours, theirs = read_image(tmp_path / "ours.exr"), read_image(tmp_path / "oiio.exr")
    assert np.array_equal(ours, theirs) and np.array_equal(ours, halves.astype(np.float32))
    with OpenEXR.File(str(tmp_path / "ours.exr")) as exr:
        assert np.array_equal(exr.channels()["RGBA"].pixels, halves)
        assert exr.header()["compression"] == OpenEXR.ZIP_COMPRESSION


def test_one_channel_is_y_as_oiio_writes_it(tmp_path):
    """The depth map's EXR (atlas/depth.py): one half channel, named Y as OIIO names it."""
    depth = _halves()[..., 3:] * 2 - 1
    write_half_exr(tmp_path / "ours.exr", depth)
    spec = oiio.ImageSpec(depth.shape[1], depth.shape[0], 1, "half")
    spec.attribute("compression", "zip")
    out = oiio.ImageOutput.create(str(tmp_path / "oiio.exr"))
    assert out.open(str(tmp_path / "oiio.exr"), spec) and out.write_image(depth)
    out.close()
    for name in ("ours", "oiio"):
        image = oiio.ImageInput.open(str(tmp_path / f"{name}.exr"))
        assert image.spec().channelnames == ("Y",), name
        image.close()
    ours, theirs = read_image(tmp_path / "ours.exr"), read_image(tmp_path / "oiio.exr")
    assert ours.shape == depth.shape and np.array_equal(ours, theirs)
    assert np.array_equal(ours, depth.astype(np.float32))


def test_bytes_depend_on_neither_the_run_nor_the_threads(tmp_path):
    halves = _halves(300, 200)
    for name, threads in (("a", 1), ("b", 1), ("c", 2), ("d", 7)):
        write_half_exr(tmp_path / f"{name}.exr", halves, threads)
    first = (tmp_path / "a.exr").read_bytes()
    assert all((tmp_path / f"{n}.exr").read_bytes() == first for n in "bcd")


def test_a_flipped_float_view_is_rounded_to_half_as_numpy_does(tmp_path):
    values = np.random.default_rng(2).uniform(0, 70000, (16, 8, 4)).astype(np.float32)
    write_exr(tmp_path / "a.exr", values[::-1])
    with np.errstate(over="ignore"):
        expected = values[::-1].astype(np.float16).astype(np.float32)
    assert np.array_equal(read_image(tmp_path / "a.exr"), expected)


def test_an_unwritable_path_is_one_clear_error(tmp_path):
    with pytest.raises(CloudbakeError, match="cannot write image"):
        write_half_exr(tmp_path / "missing" / "a.exr", _halves(4, 4))


def test_a_png_only_bake_never_imports_openexr(tmp_path):
    """`bake --format png` imports only what it uses: OpenEXR is the EXR writer's alone, and
    fly's renderer, the page and the farm (Dask) are other commands'."""
    code = ("import sys\n"
            "from click.testing import CliRunner\n"
            "from cloudbake.cli.main import cli\n"
            f"args = ['bake', {str(EXAMPLES / 'cumulus.usda')!r}, '-o', {str(tmp_path / 'b')!r},"
            " '--format', 'png', '--frames', '2', '--tile', '32', '-q']\n"
            "result = CliRunner().invoke(cli, args)\n"
            "assert result.exit_code == 0, result.output\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('OpenEXR', 'dask',"
            " 'distributed', 'playwright') or m == 'cloudbake.atlas.exr_file'"
            " or m.split('.')[:2] in (['cloudbake', 'fly'], ['cloudbake', 'many'],"
            " ['cloudbake', 'view'])))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
    assert (tmp_path / "b" / "cumulus" / "atlas.png").is_file()
    assert not (tmp_path / "b" / "cumulus" / "atlas.exr").exists()
