"""The depth map in the runtimes that read it: `fly --mode atlas` (the page's parallax.glsl,
desktop GL) and `view`; a manifest that declares a depth map whose file is missing or of the
wrong size is one line and exit 1 in `view`, `fly` and `compare`, which checks the depth map
like any image."""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.depth import write_depth_exr
from cloudbake.atlas.images import read_image
from cloudbake.atlas.runtime import reconstruct
from cloudbake.fly.atlas import AtlasDrawer
from cloudbake.generate import generate_stage
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up, ortho_view_projection
from tests.clouds import random_directions


@pytest.fixture(scope="module")
def stage(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("depth_rt") / "field.usda"
    generate_stage("field", str(path), seed=1, particles=600)
    return path


def _bake(stage: Path, out: Path, *extra: str) -> Path:
    result = CliRunner().invoke(cli, ["bake", str(stage), "-o", str(out), "--frames", "4",
                                      "--tile", "32", "-q", *extra], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def bakes(stage, tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("depth_bakes")
    return {"plain": _bake(stage, root / "plain", "--maps", "none"),
            "depth": _bake(stage, root / "depth", "--maps", "depth"),
            "spread": _bake(stage, root / "spread", "--maps", "depth,spread")}


def _fly(stage: Path, out: Path, bake: Path):
    return CliRunner().invoke(cli, ["fly", str(stage), "-o", str(out), "--frames", "2",
                                    "--size", "96x54", "--mode", "atlas", "--bake", str(bake),
                                    "--check", "--no-video", "--json"])


def _one_line(result, *words) -> None:
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cloudbake: error:"), result.stderr
    assert all(w in lines[0] for w in words), lines[0]


def test_fly_atlas_mode_runs_with_parallax(stage, bakes, tmp_path):
    plain = _fly(stage, tmp_path / "plain", bakes["plain"])
    parallax = _fly(stage, tmp_path / "parallax", bakes["depth"])
    assert plain.exit_code == 0 and parallax.exit_code == 0, parallax.output
    # The same frames drawn through their depth: other pixels (the next test says which).
    assert json.loads(parallax.output)["rms_vs_direct"]["mean"] != \
        json.loads(plain.output)["rms_vs_direct"]["mean"]


@pytest.mark.parametrize("maps", ["depth", "spread"])
def test_fly_atlas_parallax_equals_the_numpy_runtime(ctx, bakes, maps):
    """AtlasDrawer, seen by an orthographic camera that its quad fills at the frames' content
    size, against reconstruct(depth=) of the same EXRs (and spread=: volumetric parallax)."""
    folder = next(p for p in bakes[maps].iterdir() if (p / "atlas.json").is_file())
    manifest = json.loads((folder / "atlas.json").read_text())
    atlas, depth = read_image(folder / "atlas.exr"), read_image(folder / "depth.exr")
    spread = read_image(folder / "spread.exr") if maps == "spread" else None
    cloud = replace(Cloud.from_arrays(folder.name, [[0.0, 0.0, 0.0]], [1.0]), name=folder.name)
    drawer = AtlasDrawer(ctx, bakes[maps], [cloud])
    baked = drawer.baked[0]
    n = manifest["cloudbake"]["tile"]["content"]
    errors, apart = [], []
    try:
        for d in random_directions(12, seed=8):
            eye = baked.centre + d * 50.0 * baked.radius  # far: the blend's direction is d
            to_clip = ortho_view_projection(d, frame_up(d), baked.centre - eye, baked.radius,
                                            margin=48.0)
            with FloatTarget(ctx, n) as target:
                target.clear()
                target.fbo.viewport = (0, 0, n, n)
                drawer.draw(target.fbo, 0, eye, to_clip)
                got = target.read().astype(np.float64)
            want = reconstruct(atlas, manifest, d, depth=depth, spread=spread)
            errors.append(float(np.sqrt(np.mean((got - want) ** 2))))
            if spread is not None:  # the march is not the fixed point it replaces
                apart.append(float(np.abs(want - reconstruct(atlas, manifest, d,
                                                             depth=depth)).max()))
    finally:
        drawer.release()
    assert max(errors) <= TOL.view_rms, errors
    assert not apart or max(apart) > 0.05, apart


def _broken(bakes, tmp_path: Path, how: str, kind: str = "depth") -> Path:
    """A copy of a bake whose depth.exr (or with `kind` "spread", spread.exr) is missing or
    16×16."""
    copy = shutil.copytree(bakes[kind], tmp_path / "broken")
    for cloud in (p for p in copy.iterdir() if (p / "atlas.json").is_file()):
        if how == "missing":
            (cloud / f"{kind}.exr").unlink()
        else:
            write_depth_exr(cloud, np.zeros((16, 16), dtype=np.float32))
            if kind == "spread":
                (cloud / "depth.exr").replace(cloud / "spread.exr")
                shutil.copy(bakes[kind] / cloud.name / "depth.exr", cloud / "depth.exr")
    return copy


@pytest.mark.parametrize("kind", ["depth", "spread"])
@pytest.mark.parametrize("how", ["missing", "wrong size"])
def test_fly_names_the_bad_depth_map(stage, bakes, tmp_path, how, kind):
    broken = _broken(bakes, tmp_path, how, kind)
    result = _fly(stage, tmp_path / "out", broken)
    _one_line(result, f"{kind}.exr", f"{kind} map", "missing" if how == "missing" else "16×16")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("kind", ["depth", "spread"])
@pytest.mark.parametrize("how", ["missing", "wrong size"])
def test_view_names_the_bad_depth_map(bakes, tmp_path, how, kind):
    broken = _broken(bakes, tmp_path, how, kind)
    result = CliRunner().invoke(cli, ["view", str(broken), "--no-browser"])
    _one_line(result, f"{kind}.exr", f"{kind} map",
              "missing" if how == "missing" else "tiled as the atlas")
    assert "serving" not in result.stdout


def test_compare_checks_the_depth_map_like_any_image(bakes, tmp_path):
    same = CliRunner().invoke(cli, ["compare", str(bakes["depth"]), str(bakes["depth"]),
                                    "--json"])
    assert same.exit_code == 0, same.output
    compared = {i["name"].split("/")[-1] for c in json.loads(same.output)["clouds"]
                for i in c["images"]}
    assert {"depth.exr", "depth.png"} <= compared
    spread = CliRunner().invoke(cli, ["compare", str(bakes["spread"]), str(bakes["spread"]),
                                      "--json"])
    assert spread.exit_code == 0, spread.output
    assert {"spread.exr", "spread.png"} <= {i["name"].split("/")[-1]
                                            for c in json.loads(spread.output)["clouds"]
                                            for i in c["images"]}
    for how in ("missing", "wrong size"):
        broken = _broken(bakes, tmp_path / how.replace(" ", "_"), how)
        result = CliRunner().invoke(cli, ["compare", str(bakes["depth"]), str(broken)])
        assert result.exit_code == 1, result.output
        assert "depth.exr" in result.output
