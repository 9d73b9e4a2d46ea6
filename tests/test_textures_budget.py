"""`--vram-budget`: tiles across all clouds that fit, the largest zoom error the smallest that
fits (against brute force), the smallest meetable budget named, and a 40-cloud field."""

from __future__ import annotations

import itertools
import json
import re

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.errors import CloudbakeError
from cloudbake.generate import cumulus_arrays, sun
from cloudbake.scene import Cloud
from cloudbake.textures.formats import gpu_bytes
from cloudbake.usd.write import write_points_stage
from cloudbake.views.budget import MIB, BudgetCloud, fit_budget


def _clouds(rng, n: int) -> list[BudgetCloud]:
    return [BudgetCloud(f"/World/c{i}", int(rng.integers(4, 17)), int(rng.integers(4, 17)),
                        256, 8, float(rng.uniform(60, 240))) for i in range(n)]


def _bytes(cloud: BudgetCloud, cell: int, fmt: str) -> int:
    return gpu_bytes(fmt, cloud.cols * cell, cloud.rows * cell)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("fmt", ["ktx2-bc7", "ktx2-astc", "png"])
def test_largest_zoom_error_is_the_smallest_that_fits(seed, fmt):
    rng = np.random.default_rng(seed)
    clouds = _clouds(rng, 3)
    full = sum(_bytes(c, 256, fmt) for c in clouds)
    budget = full * rng.uniform(0.05, 0.9) / MIB
    cells = fit_budget(clouds, budget, fmt).cells
    used = sum(_bytes(c, cell, fmt) for c, cell in zip(clouds, cells, strict=True))
    assert used <= budget * MIB
    worst = max(c.zoom_error(cell) for c, cell in zip(clouds, cells, strict=True))
    best = min(max(c.zoom_error(cell) for c, cell in zip(clouds, combo, strict=True))
               for combo in itertools.product((256, 128, 64, 32), repeat=3)
               if sum(_bytes(c, cell, fmt) for c, cell in zip(clouds, combo, strict=True))
               <= budget * MIB)
    assert worst == pytest.approx(best)


def test_an_unmeetable_budget_names_the_smallest_that_can_be_met():
    clouds = _clouds(np.random.default_rng(1), 4)
    with pytest.raises(CloudbakeError) as caught:
        fit_budget(clouds, 0.01, "ktx2-bc7")
    smallest = float(re.search(r"smallest budget that can be met is ([0-9.]+) MiB",
                               str(caught.value)).group(1))
    cells = fit_budget(clouds, smallest, "ktx2-bc7").cells
    assert cells == [32] * 4  # the smallest tiles an 8-px gutter leaves room in
    with pytest.raises(CloudbakeError):
        fit_budget(clouds, smallest - 0.01, "ktx2-bc7")


@pytest.fixture(scope="module")
def forty_clouds(tmp_path_factory):
    """A generated field of 40 cumulus, 8 × 5 on a 1.5 km grid, 300–600 m across."""
    rng = np.random.default_rng(40)
    clouds = []
    for i in range(40):
        centre = np.array([(i % 8) * 1500.0, (i // 8) * 1500.0])
        positions, radii = cumulus_arrays(rng, 200, float(rng.uniform(300, 600)), centre)
        clouds.append(Cloud.from_arrays(f"cumulus_{i:02d}", positions, radii,
                                        path=f"/World/cumulus_{i:02d}"))
    path = tmp_path_factory.mktemp("field") / "field40.usda"
    write_points_stage(path, clouds, [sun()])
    return path


def test_forty_clouds_fit_256_mib(forty_clouds):
    result = CliRunner().invoke(cli, ["inspect", str(forty_clouds), "--json", "--texture",
                                      "dds-bc7", "--vram-budget", "256"],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    plans, vram = report["plans"], report["vram"]
    assert len(plans) == 40 and vram["budget_format"] == "dds-bc7"
    assert vram["bytes"]["dds-bc7"] <= 256 * MIB
    assert sum(p["vram"]["dds-bc7"] for p in plans) == vram["bytes"]["dds-bc7"]
    assert vram["largest_zoom_error"] == max(p["zoom_error"] for p in plans) > 1.0
    halved = [p for p in plans if "--vram-budget 256 MiB" in p["tile_reason"]]
    assert halved and all(p["clamped"] for p in halved)
    # Without the budget the same field asks for more than 256 MiB of BC7.
    plain = json.loads(CliRunner().invoke(cli, ["inspect", str(forty_clouds), "--json",
                                                "--texture", "dds-bc7"]).output)
    assert plain["vram"]["bytes"]["dds-bc7"] > 256 * MIB


def test_the_depth_map_counts_and_maps_none_plans_without_it(forty_clouds):
    """inspect plans with the bake's maps: the default depth map's BC4 chain is half a BC7
    chain (8 bytes a 4x4 block against 16), so the budget halves more tiles with it."""
    def plan(*args):
        result = CliRunner().invoke(cli, ["inspect", str(forty_clouds), "--json", "--texture",
                                          "dds-bc7", *args])
        assert result.exit_code == 0, result.output
        return json.loads(result.output)["vram"]

    with_depth, without = plan(), plan("--maps", "none")
    assert with_depth["bytes"]["dds-bc7"] * 2 == without["bytes"]["dds-bc7"] * 3
    budget_depth, budget_none = plan("--vram-budget", "256"), plan("--vram-budget", "256",
                                                                   "--maps", "none")
    assert max(budget_depth["bytes"]["dds-bc7"], budget_none["bytes"]["dds-bc7"]) <= 256 * MIB
    assert budget_depth["largest_zoom_error"] > budget_none["largest_zoom_error"] > 1.0


def test_unmeetable_budget_is_one_line_exit_1(forty_clouds):
    result = CliRunner().invoke(cli, ["inspect", str(forty_clouds), "--texture", "dds-bc7",
                                      "--vram-budget", "1"])
    assert result.exit_code == 1
    assert "smallest budget that can be met is" in result.output
    assert "Traceback" not in result.output


def test_a_given_tile_is_kept_and_an_unmet_budget_says_so():
    from pathlib import Path

    cumulus = Path(__file__).resolve().parent.parent / "examples" / "cumulus.usda"
    result = CliRunner().invoke(cli, ["inspect", str(cumulus), "--tile", "256", "--texture",
                                      "dds-bc7", "--vram-budget", "1"])
    assert result.exit_code == 1
    # 16x16 tiles of 256 px: a 4096² BC7 chain (16 MiB at level 0, 4/3 with mips, the 4x4
    # blocks of the last levels rounding up to 21.34) plus the depth map's BC4 chain (half
    # a byte a texel: 10.67).
    assert "32.01 MiB" in result.output and "--tile 256 is kept as given" in result.output
    fits = CliRunner().invoke(cli, ["inspect", str(cumulus), "--json", "--tile", "256",
                                    "--texture", "dds-bc7", "--vram-budget", "33"])
    assert json.loads(fits.output)["plans"][0]["tile"] == 256


def test_inspect_text_names_the_budget_and_the_video_memory():
    from pathlib import Path

    cumulus = Path(__file__).resolve().parent.parent / "examples" / "cumulus.usda"
    text = CliRunner().invoke(cli, ["inspect", str(cumulus), "--texture", "dds-bc7",
                                    "--vram-budget", "10"]).output
    assert "halved to 128 px to fit --vram-budget 10 MiB" in text
    # A 2048² atlas with mips (4/3 of level 0) and its depth map: RGBA8 16 MiB + R16 8 MiB,
    # RGBA half 32 MiB + R16F 8 MiB, BC7 4 MiB + BC4 2 MiB.
    assert ("video memory (mips included): png 32.00 MiB, exr 53.33 MiB, dds-bc7 8.00 MiB; "
            "budget 10 MiB of dds-bc7, largest zoom error 2.09×") in text
    plain = CliRunner().invoke(cli, ["inspect", str(cumulus)]).output
    assert "video memory" not in plain
