"""`--vram-budget` with ktx2-astc chooses each cloud's ASTC footprint (textures/choose.py):
coarser blocks that hold the quality floor before any tile is halved, finer ones where a tile
needs them; the plan against brute force over every (tile, footprint) assignment; the probe
against the written atlas; the files decoded by a decoder we did not write."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.exposure import expose
from cloudbake.atlas.images import read_image
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.generate import cumulus_arrays, sun
from cloudbake.scene import Cloud
from cloudbake.textures.choose import (
    DEFAULT_FOOTPRINT,
    QUALITY_FLOOR_DB,
    choose_footprint,
    content_mask,
    psnr_db,
)
from cloudbake.textures.formats import ASTC_FOOTPRINTS, gpu_bytes
from cloudbake.textures.ktx2 import ktx2_header, read_levels
from cloudbake.usd.write import write_points_stage
from cloudbake.views.budget import MIB, BudgetCloud, cloud_vram, fit_budget

BLOCKS = list(ASTC_FOOTPRINTS)  # finest first


def _quality(seed: int, n: int):
    """A made-up probe: per cloud a PSNR at its zoom-rule cell falling with the footprint's
    area and 4 dB a halving of the tile (smoother clouds hold coarser blocks)."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(36.0, 46.0, n)

    def quality(i: int, cell: int) -> dict:
        halvings = np.log2(256 // cell)
        return {b: float(base[i] + 12.0 - 1.9 * b[0] - 4.0 * halvings) for b in BLOCKS}
    return quality


def _clouds(n: int, seed: int) -> list[BudgetCloud]:
    rng = np.random.default_rng(seed)
    return [BudgetCloud(f"/c{i}", 4, 4, 256, 8, float(rng.uniform(100, 240)))
            for i in range(n)]


def _bytes(cloud: BudgetCloud, cell: int, block) -> int:
    return cloud_vram(cloud.cols, cloud.rows, cell, 1, ["ktx2-astc"],
                      blocks={"ktx2-astc": block})["ktx2-astc"]


def test_a_budget_with_room_keeps_six_by_six_where_it_holds_the_floor():
    clouds, quality = _clouds(4, 1), _quality(1, 4)
    choice = fit_budget(clouds, 1e6, "ktx2-astc", quality)
    assert choice.cells == [c.cell for c in clouds]
    for i, block in enumerate(choice.blocks):
        assert block == choose_footprint(quality(i, 256))
        assert quality(i, 256)[block] >= QUALITY_FLOOR_DB or block == BLOCKS[0]
        if quality(i, 256)[DEFAULT_FOOTPRINT] >= QUALITY_FLOOR_DB:
            assert block == DEFAULT_FOOTPRINT


def test_coarser_blocks_come_before_any_halved_tile():
    clouds, quality = _clouds(5, 2), _quality(2, 5)
    roomy = fit_budget(clouds, 1e6, "ktx2-astc", quality)
    full = sum(_bytes(c, c.cell, b) for c, b in zip(clouds, roomy.blocks, strict=True))
    cheapest = sum(_bytes(c, c.cell, max((b for b in BLOCKS if quality(i, c.cell)[b]
                                          >= QUALITY_FLOOR_DB), key=BLOCKS.index, default=b0))
                   for i, (c, b0) in enumerate(zip(clouds, roomy.blocks, strict=True)))
    assert cheapest < full
    choice = fit_budget(clouds, (cheapest + full) / 2 / MIB, "ktx2-astc", quality)
    assert choice.cells == [c.cell for c in clouds]  # no tile halved: the blocks paid
    assert any(BLOCKS.index(b) > BLOCKS.index(r) for b, r in zip(choice.blocks, roomy.blocks,
                                                                  strict=True))
    for i, block in enumerate(choice.blocks):
        assert quality(i, choice.cells[i])[block] >= QUALITY_FLOOR_DB


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_the_largest_zoom_error_is_the_smallest_any_assignment_reaches(seed):
    """Brute force over every (cell, footprint) of three clouds: no assignment that fits and
    holds the floor (or takes the finest block where none holds it) has a smaller largest
    zoom error than the planner's, and the planner's fits and holds it."""
    clouds, quality = _clouds(3, seed), _quality(seed, 3)
    cells = [256, 128, 64, 32]
    total = sum(_bytes(c, 256, DEFAULT_FOOTPRINT) for c in clouds)
    for budget in (total * 0.8, total * 0.3, total * 0.1):
        choice = fit_budget(clouds, budget / MIB, "ktx2-astc", quality)
        used = sum(_bytes(c, cell, b) for c, cell, b in zip(clouds, choice.cells, choice.blocks,
                                                            strict=True))
        assert used <= budget
        for i, (cell, block) in enumerate(zip(choice.cells, choice.blocks, strict=True)):
            q = quality(i, cell)
            assert q[block] >= QUALITY_FLOOR_DB or all(v < QUALITY_FLOOR_DB for v in q.values())
        mine = max(c.zoom_error(cell) for c, cell in zip(clouds, choice.cells, strict=True))
        best = np.inf
        for assignment in itertools.product(itertools.product(cells, BLOCKS), repeat=3):
            ok = all(quality(i, cell)[b] >= QUALITY_FLOOR_DB
                     or (b == BLOCKS[0] and max(quality(i, cell).values()) < QUALITY_FLOOR_DB)
                     for i, (cell, b) in enumerate(assignment))
            size = sum(_bytes(c, cell, b) for c, (cell, b) in zip(clouds, assignment,
                                                                   strict=True))
            if ok and size <= budget:
                best = min(best, max(c.zoom_error(cell)
                                     for c, (cell, _) in zip(clouds, assignment, strict=True)))
        assert mine == pytest.approx(best), (budget, mine, best)


def test_a_halved_tile_takes_a_finer_block_where_its_own_fails_the_floor():
    cloud = BudgetCloud("/c", 4, 4, 256, 8, 200.0)

    def quality(i, cell):  # 8×8 holds at 256 px, only 5×5 at 128 px
        return {(4, 4): 50.0, (5, 5): 44.0 if cell == 256 else 39.0,
                (6, 6): 42.0 if cell == 256 else 36.0, (8, 8): 39.0 if cell == 256 else 30.0}
    at_8 = _bytes(cloud, 256, (8, 8))
    choice = fit_budget([cloud], (at_8 - 1) / MIB, "ktx2-astc", quality)
    assert choice.cells == [128] and choice.blocks == [(5, 5)]


# --- the bake -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def field(tmp_path_factory) -> Path:
    """Four generated cumulus, 300–600 m across."""
    rng = np.random.default_rng(40)
    clouds = []
    for i in range(4):
        positions, radii = cumulus_arrays(rng, 200, float(rng.uniform(300, 600)),
                                          np.array([i * 1500.0, 0.0]))
        clouds.append(Cloud.from_arrays(f"cumulus_{i}", positions, radii,
                                        path=f"/World/cumulus_{i}"))
    path = tmp_path_factory.mktemp("field") / "field.usda"
    write_points_stage(path, clouds, [sun()])
    return path


ARGS = ["--frames", "4", "--texture", "ktx2-astc", "--maps", "none"]


def _plain_bytes(path: Path) -> int:
    report = json.loads(CliRunner().invoke(cli, ["inspect", str(path), "--json", *ARGS]).output)
    return report["vram"]["bytes"]["ktx2-astc"]


@pytest.fixture(scope="module")
def baked(field, tmp_path_factory) -> tuple[Path, int]:
    budget = 0.7 * _plain_bytes(field) / MIB
    out = tmp_path_factory.mktemp("baked") / "out"
    result = CliRunner().invoke(cli, ["bake", str(field), "-o", str(out), "-q", *ARGS,
                                      "--vram-budget", f"{budget:.3f}"])
    assert result.exit_code == 0, result.output
    return out, budget


def test_the_bake_chooses_blocks_records_them_and_the_files_hold_them(baked, validate_outputs):
    out, budget = baked
    report = validate_outputs(out)
    assert report["vram"]["bytes"]["ktx2-astc"] <= budget * MIB
    blocks = [c["footprints"]["ktx2-astc"]["block"] for c in report["clouds"]]
    assert "ASTC_8x8" in blocks  # 70 % of the plain bytes: some cloud went coarser
    assert all(not c["clamped"] for c in report["clouds"])  # ... before any tile halved
    for cloud in report["clouds"]:
        folder = out / cloud["name"]
        chosen = cloud["footprints"]["ktx2-astc"]
        w, h = (int(v) for v in chosen["block"].removeprefix("ASTC_").split("x"))
        manifest = json.loads((folder / "atlas.json").read_text())
        entry = manifest["cloudbake"]["textures"]["files"]["atlas.astc.ktx2"]
        assert entry["block"] == chosen["block"]
        size = manifest["meta"]["size"]
        assert entry["gpu_bytes"] == gpu_bytes("ktx2-astc", size["w"], size["h"], block=(w, h))
        data = (folder / "atlas.astc.ktx2").read_bytes()
        srgb, _ = ASTC_FOOTPRINTS[(w, h)]
        assert ktx2_header(data)["format"] == srgb
        facts = cloud["textures"]["files"]["atlas.astc.ktx2"]
        # The probe's PSNR of the chosen block holds the floor; so does the written atlas,
        # decoded by texture2ddecoder, and within 1 dB of the probe's prediction.
        assert chosen["probe_psnr_db"][chosen["block"]] >= QUALITY_FLOOR_DB
        measured = _independent_psnr(folder, manifest, data, (w, h))
        # Against atlas.exr's half floats, not the bake's float32 atlas: within 0.15 dB.
        assert measured == pytest.approx(facts["psnr_db"], abs=0.15)
        assert measured >= QUALITY_FLOOR_DB - 0.5
        assert abs(measured - chosen["probe_psnr_db"][chosen["block"]]) < 1.0


def _independent_psnr(folder: Path, manifest: dict, data: bytes, block) -> float:
    decoder = pytest.importorskip("texture2ddecoder", reason="texture2ddecoder not installed")
    size = manifest["meta"]["size"]
    w, h = size["w"], size["h"]
    raw = decoder.decode_astc(read_levels(data)[0], w, h, *block)
    decoded = np.frombuffer(raw, dtype=np.uint8).reshape(h, w, 4)[..., [2, 1, 0, 3]]
    reference = expose(read_image(folder / "atlas.exr"),
                       manifest["cloudbake"]["exposure"]["factor"])
    tile = manifest["cloudbake"]["tile"]
    mask = content_mask(AtlasLayout(w // tile["cell"], h // tile["cell"], tile["cell"],
                                    tile["gutter"]))
    return psnr_db(decoded, reference, mask)


def test_inspect_plans_the_blocks_the_bake_chose(baked, field):
    out, budget = baked
    report = json.loads(CliRunner().invoke(cli, ["inspect", str(field), "--json", *ARGS,
                                                 "--vram-budget", f"{budget:.3f}"]).output)
    bake = json.loads((out / "report.json").read_text())
    assert [p["footprints"] for p in report["plans"]] == [c["footprints"]
                                                          for c in bake["clouds"]]
    text = CliRunner().invoke(cli, ["inspect", str(field), *ARGS, "--vram-budget",
                                    f"{budget:.3f}"]).output
    assert "ktx2-astc: ASTC_" in text and "probe frames, floor 38 dB" in text


def test_without_a_budget_astc_stays_six_by_six(field, tmp_path):
    report = json.loads(CliRunner().invoke(cli, ["inspect", str(field), "--json",
                                                 *ARGS]).output)
    assert all("footprints" not in p for p in report["plans"])


@pytest.mark.slow  # a Node checker
def test_ktx_parse_reads_the_chosen_footprint(baked, tmp_path):
    from tests.texture_readers import ktx_parse

    out, _ = baked
    report = json.loads((out / "report.json").read_text())
    for cloud in report["clouds"]:
        block = cloud["footprints"]["ktx2-astc"]["block"]
        w, h = (int(v) for v in block.removeprefix("ASTC_").split("x"))
        parsed = ktx_parse(out / cloud["name"] / "atlas.astc.ktx2", tmp_path)
        assert parsed["vkFormat"] == ASTC_FOOTPRINTS[(w, h)][0]
        (dfd,) = parsed["dfd"]
        assert dfd["colorModel"] == 162 and dfd["texelBlockDimension"] == [w - 1, h - 1, 0, 0]


def test_an_unmeetable_budget_names_the_smallest_at_the_floor():
    clouds, quality = _clouds(2, 6), _quality(6, 2)
    with pytest.raises(Exception, match="coarsest footprints holding 38 dB") as caught:
        fit_budget(clouds, 1e-4, "ktx2-astc", quality)
    smallest = float(str(caught.value).split("smallest budget that can be met is ")[1]
                     .split(" MiB")[0])
    met = fit_budget(clouds, smallest, "ktx2-astc", quality)  # that one is met, and holds
    assert sum(_bytes(c, cell, b) for c, cell, b in zip(clouds, met.cells, met.blocks,
                                                        strict=True)) <= smallest * MIB


def test_view_checks_the_chosen_footprint_against_the_manifest(baked, tmp_path):
    """The page's loader is handed what the manifest declares: a budget-chosen footprint
    passes view's check, and the same file declared as another footprint is refused."""
    import shutil

    from cloudbake.errors import CloudbakeError
    from cloudbake.view.bake_folder import read_bake_folder

    out, _ = baked
    folder = read_bake_folder(out, texture="ktx2-astc")
    assert all(a.textures["ktx2-astc"]["image"].endswith("atlas.astc.ktx2")
               for a in folder.atlases)
    copy = shutil.copytree(out, tmp_path / "copy")
    report = json.loads((out / "report.json").read_text())
    name = report["clouds"][0]["name"]
    manifest_path = copy / name / "atlas.json"
    manifest = json.loads(manifest_path.read_text())
    entry = manifest["cloudbake"]["textures"]["files"]["atlas.astc.ktx2"]
    entry["block"] = "ASTC_4x4" if entry["block"] != "ASTC_4x4" else "ASTC_8x8"
    manifest_path.write_text(json.dumps(manifest))
    with pytest.raises(CloudbakeError, match="does not match its manifest"):
        read_bake_folder(copy, texture="ktx2-astc")
