"""compare_images: the OIIO testsuite policy on PNG (8-bit) and EXR (half), numbers vs numpy."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cloudbake.compare import DIFF_GAIN, Thresholds, compare_images, write_diff
from cloudbake.errors import CloudbakeError
from cloudbake.tolerances import TOL
from tests.compare_builders import (
    is_close,
    oracle,
    random_rgba,
    read_float,
    write_exr,
    write_png,
)

FORMATS = ("png", "exr")
#: Per format: a change under `fail` (one 8-bit step is 0.0039), and one between fail and hardfail.
BELOW_FAIL = {"png": 1 / 255, "exr": 0.003}
OVER_FAIL = {"png": 2 / 255, "exr": 0.008}
OVER_HARDFAIL = 0.05


def write(fmt: str, path, values: np.ndarray) -> np.ndarray:
    """Write 0..1 values in the format; return what the file holds, normalised to 0..1."""
    if fmt == "png":
        return write_png(path, np.round(np.clip(values, 0, 1) * 255).astype(np.uint8))
    return write_exr(path, values)


def pair(tmp_path, fmt: str, change) -> tuple:
    """(ref path, new path, stored ref, stored new) with new = change(copy of ref values)."""
    rng = np.random.default_rng(7)
    ref_path, new_path = tmp_path / f"ref.{fmt}", tmp_path / f"new.{fmt}"
    ref = write(fmt, ref_path, random_rgba(rng))
    new = write(fmt, new_path, change(ref.copy(), rng))
    return ref_path, new_path, ref, new


def check_numbers(verdict, ref: np.ndarray, new: np.ndarray, fail: float = 0.004) -> None:
    expected = oracle(ref, new, fail)
    assert is_close(verdict.max_error, expected["max"])
    assert is_close(verdict.mean_error, expected["mean"])
    assert verdict.nfail == expected["nfail"]
    assert is_close(verdict.fail_percent, expected["percent"])
    assert verdict.npixels == ref.shape[0] * ref.shape[1]
    x, y = verdict.max_at
    assert is_close(float(np.abs(ref[y, x] - new[y, x]).max()), expected["max"])


@pytest.mark.parametrize("fmt", FORMATS)
def test_identical_images_pass(tmp_path, fmt):
    ref_path, new_path, ref, new = pair(tmp_path, fmt, lambda v, rng: v)
    verdict = compare_images(ref_path, new_path, Thresholds())
    assert verdict.passed, verdict.reason
    assert verdict.max_error == 0.0 and verdict.nfail == 0
    check_numbers(verdict, ref, new)


@pytest.mark.parametrize("fmt", FORMATS)
def test_change_below_fail_everywhere_passes(tmp_path, fmt):
    def everywhere(values, rng):
        return values + BELOW_FAIL[fmt] * rng.choice([-1.0, 1.0], size=values.shape)

    ref_path, new_path, ref, new = pair(tmp_path, fmt, everywhere)
    verdict = compare_images(ref_path, new_path, Thresholds())
    assert verdict.passed, verdict.reason
    assert verdict.max_error > 0.002  # the change is really there
    check_numbers(verdict, ref, new)
    assert verdict.nfail == 0


@pytest.mark.parametrize("fmt", FORMATS)
def test_one_pixel_over_hardfail_fails(tmp_path, fmt):
    def one_value(values, rng):
        values[40, 70, 1] += OVER_HARDFAIL
        return values

    ref_path, new_path, ref, new = pair(tmp_path, fmt, one_value)
    verdict = compare_images(ref_path, new_path, Thresholds())
    assert not verdict.passed
    assert "hardfail" in verdict.reason and "failpercent" not in verdict.reason  # 1 px < 0.02 %
    assert verdict.max_at == (70, 40) and verdict.max_channel == "G"
    check_numbers(verdict, ref, new)


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize(("count", "passes"), [(3, True), (4, False)])
def test_small_change_fails_only_on_more_than_failpercent(tmp_path, fmt, count, passes):
    # 128 × 128 pixels: 0.02 % is 3.28 pixels, so 3 changed pixels pass and 4 fail.
    def some_pixels(values, rng):
        for index in rng.choice(128 * 128, size=count, replace=False):
            values[index // 128, index % 128, rng.integers(4)] += OVER_FAIL[fmt]
        return values

    ref_path, new_path, ref, new = pair(tmp_path, fmt, some_pixels)
    verdict = compare_images(ref_path, new_path, Thresholds())
    assert verdict.passed is passes, verdict.reason
    assert verdict.nfail == count
    check_numbers(verdict, ref, new)
    assert passes or "failpercent" in verdict.reason


@pytest.mark.parametrize("fmt", FORMATS)
def test_numbers_match_numpy_on_scattered_changes(tmp_path, fmt):
    def scattered(values, rng):
        mask = rng.random(values.shape) < 0.05
        return values + mask * rng.uniform(-0.03, 0.03, size=values.shape)

    ref_path, new_path, ref, new = pair(tmp_path, fmt, scattered)
    for fail in (0.004, 0.01, 0.02):
        verdict = compare_images(ref_path, new_path, Thresholds(fail=fail, hardfail=1.0))
        check_numbers(verdict, ref, new, fail)
        assert verdict.passed is (verdict.fail_percent <= 0.02)


def test_size_mismatch_fails(tmp_path):
    write_exr(tmp_path / "ref.exr", np.zeros((16, 16, 4)))
    write_exr(tmp_path / "new.exr", np.zeros((16, 17, 4)))
    verdict = compare_images(tmp_path / "ref.exr", tmp_path / "new.exr", Thresholds())
    assert not verdict.passed
    assert "size differs" in verdict.reason and "16x16" in verdict.reason
    assert "17x16" in verdict.reason and verdict.max_error is None


def test_channel_count_mismatch_fails(tmp_path):
    write_png(tmp_path / "ref.png", np.zeros((16, 16, 4), np.uint8))
    write_png(tmp_path / "new.png", np.zeros((16, 16, 3), np.uint8))
    verdict = compare_images(tmp_path / "ref.png", tmp_path / "new.png", Thresholds())
    assert not verdict.passed
    assert "channel count differs" in verdict.reason and "R,G,B,A" in verdict.reason


@pytest.mark.parametrize("missing", ["ref", "new"])
def test_missing_file_fails_naming_it(tmp_path, missing):
    present = "new" if missing == "ref" else "ref"
    write_png(tmp_path / f"{present}.png", np.zeros((4, 4, 3), np.uint8))
    verdict = compare_images(tmp_path / "ref.png", tmp_path / "new.png", Thresholds())
    assert not verdict.passed
    assert "missing" in verdict.reason and f"{missing}.png" in verdict.reason
    assert f"{present}.png" not in verdict.reason


def test_unreadable_file_fails_naming_it(tmp_path):
    write_png(tmp_path / "ref.png", np.zeros((4, 4, 3), np.uint8))
    (tmp_path / "new.png").write_bytes(b"not a png at all")
    verdict = compare_images(tmp_path / "ref.png", tmp_path / "new.png", Thresholds())
    assert not verdict.passed
    assert "unreadable" in verdict.reason and "new.png" in verdict.reason


def test_colour_under_zero_alpha_is_compared(tmp_path):
    # Straight-alpha atlases dilate colour into empty texels; read premultiplied it would vanish.
    ref = np.zeros((32, 32, 4), np.uint8)
    ref[..., :3] = 200
    new = ref.copy()
    new[..., 0] = 100
    write_png(tmp_path / "ref.png", ref)
    write_png(tmp_path / "new.png", new)
    verdict = compare_images(tmp_path / "ref.png", tmp_path / "new.png", Thresholds())
    assert not verdict.passed
    assert is_close(verdict.max_error, 100 / 255)


def test_non_finite_values_fail(tmp_path):
    ref = np.full((16, 16, 4), 0.5)
    new = ref.copy()
    new[3, 4, 0] = np.nan
    new[5, 6, 1] = np.inf
    write_exr(tmp_path / "ref.exr", ref)
    write_exr(tmp_path / "new.exr", new)
    verdict = compare_images(tmp_path / "ref.exr", tmp_path / "new.exr", Thresholds())
    assert not verdict.passed
    assert "NEW has 1 NaN and 1 Inf" in verdict.reason
    assert np.isfinite([verdict.max_error, verdict.mean_error]).all()


def test_warning_passes_but_is_flagged(tmp_path):
    ref_path, new_path, ref, new = pair(tmp_path, "exr", lambda v, rng: v + 0.002)
    thresholds = Thresholds(warn=0.001)
    verdict = compare_images(ref_path, new_path, thresholds)
    assert verdict.passed and verdict.warned
    assert verdict.nwarn == oracle(ref, new, thresholds.warn_threshold)["nfail"] > 0
    assert not compare_images(ref_path, new_path, Thresholds()).warned


def test_thresholds_defaults_and_validation():
    thresholds = Thresholds()
    assert (thresholds.fail, thresholds.failpercent, thresholds.hardfail) == (0.004, 0.02, 0.012)
    assert thresholds.warn_threshold == 2 * thresholds.fail  # the testsuite's -warn
    assert thresholds.warn_percent == thresholds.failpercent
    with pytest.raises(CloudbakeError, match="fail"):
        Thresholds(fail=-0.1)
    with pytest.raises(CloudbakeError, match="hardfail"):
        Thresholds(hardfail=float("nan"))


@pytest.mark.parametrize("fmt", FORMATS)
def test_diff_images_show_the_amplified_difference(tmp_path, fmt):
    def some_pixels(values, rng):
        values[10:20, 30:40, 0] += OVER_FAIL[fmt]
        values[50, 60, 3] -= OVER_HARDFAIL
        return values

    ref_path, new_path, ref, new = pair(tmp_path, fmt, some_pixels)
    written = write_diff(ref_path, new_path, tmp_path / "diffs", "atlas")
    assert [p.name for p in written] == ["atlas-diff.png", "atlas-alpha-diff.png"]
    assert all(p.stat().st_size > 0 for p in written)
    expected = np.clip(np.abs(ref - new) * DIFF_GAIN, 0.0, 1.0)
    colour, alpha = read_float(written[0]), read_float(written[1])
    assert colour.shape == (128, 128, 3) and alpha.shape == (128, 128, 1)
    assert np.abs(colour - expected[..., :3]).max() <= 0.5 / 255 + TOL.float32
    assert np.abs(alpha - expected[..., 3:]).max() <= 0.5 / 255 + TOL.float32
    assert colour[15, 35, 0] > 0.4 and alpha[50, 60, 0] == 1.0  # a person sees both changes


def test_diff_images_are_deterministic_and_only_where_something_differs(tmp_path):
    ref_path, new_path, _, _ = pair(tmp_path, "exr", lambda v, rng: v + 0.01)
    first = compare_images(ref_path, new_path, diff_dir=tmp_path / "a", diff_name="x")
    second = compare_images(ref_path, new_path, diff_dir=tmp_path / "b", diff_name="x")
    assert len(first.diff_images) == 2
    for a, b in zip(first.diff_images, second.diff_images, strict=True):
        assert open(a, "rb").read() == open(b, "rb").read()
    same = compare_images(ref_path, ref_path, diff_dir=tmp_path / "c")
    assert same.diff_images == () and not (tmp_path / "c").exists()


def test_rgb_image_has_no_alpha_diff(tmp_path):
    write_png(tmp_path / "ref.png", np.zeros((8, 8, 3), np.uint8))
    write_png(tmp_path / "new.png", np.full((8, 8, 3), 9, np.uint8))
    written = write_diff(tmp_path / "ref.png", tmp_path / "new.png", tmp_path / "d", "preview")
    assert [p.name for p in written] == ["preview-diff.png"]


def test_write_diff_refuses_images_of_different_size(tmp_path):
    write_png(tmp_path / "ref.png", np.zeros((8, 8, 3), np.uint8))
    write_png(tmp_path / "new.png", np.zeros((8, 9, 3), np.uint8))
    with pytest.raises(CloudbakeError, match="size differs"):
        write_diff(tmp_path / "ref.png", tmp_path / "new.png", tmp_path / "d", "preview")


@settings(max_examples=40, deadline=None)
@given(
    levels=st.lists(st.sampled_from([0.0, 0.002, 0.006, 0.02, 0.1]), min_size=64, max_size=64),
    failpercent=st.sampled_from([0.0, 2.0, 10.0]),
    hardfail=st.sampled_from([0.012, 0.05, 1.0]),
)
def test_verdict_follows_the_policy(levels, failpercent, hardfail):
    # Changes sit far from every threshold, so float32 against float64 cannot flip a decision.
    ref = np.full((8, 8, 3), 0.25)
    new = ref.copy()
    new[..., 1] += np.reshape(levels, (8, 8))
    thresholds = Thresholds(failpercent=failpercent, hardfail=hardfail)
    with tempfile.TemporaryDirectory() as folder:
        write_exr(Path(folder) / "ref.exr", ref, "float")
        write_exr(Path(folder) / "new.exr", new, "float")
        verdict = compare_images(Path(folder) / "ref.exr", Path(folder) / "new.exr", thresholds)
    expected = oracle(ref, new, thresholds.fail)
    too_many = expected["nfail"] > failpercent / 100.0 * 64
    assert verdict.passed is not (too_many or expected["max"] > hardfail)
    assert verdict.nfail == expected["nfail"]
