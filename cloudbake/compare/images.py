"""Image-against-golden comparison, the OpenImageIO testsuite's policy (README, "Golden checks").

A pixel fails when any channel differs by more than `fail` (values on 0..1; 8-bit files are read
normalised). An image fails when more than `failpercent` percent of its pixels fail, or when any
value differs by more than `hardfail`. The numbers come from ImageBufAlgo.compare.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import OpenImageIO as oiio
from OpenImageIO import ImageBuf, ImageBufAlgo, ImageInput, ImageSpec

from cloudbake.errors import CloudbakeError

#: Difference images are multiplied by this: one 8-bit step (1/255) shows as a clear grey,
#: the hard-fail limit (0.012) at about 3/4 white, anything past ~0.016 saturates.
DIFF_GAIN = 64.0


@dataclass(frozen=True)
class Thresholds:
    """The comparison policy; defaults are the OpenImageIO testsuite's (runtest.py)."""

    fail: float = 0.004  #: a pixel fails when any channel differs by more than this
    failpercent: float = 0.02  #: PERCENT of pixels allowed to fail
    hardfail: float = 0.012  #: any one value differing by more than this fails the image
    warn: float | None = None  #: None: 2 × fail, as the testsuite passes to idiff
    warnpercent: float | None = None  #: None: failpercent

    def __post_init__(self) -> None:
        for field_name in ("fail", "failpercent", "hardfail", "warn", "warnpercent"):
            value = getattr(self, field_name)
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise CloudbakeError(
                    f"threshold {field_name} must be a finite number ≥ 0, got {value!r}"
                )

    @property
    def warn_threshold(self) -> float:
        return 2.0 * self.fail if self.warn is None else self.warn

    @property
    def warn_percent(self) -> float:
        return self.failpercent if self.warnpercent is None else self.warnpercent

    def to_dict(self) -> dict:
        return {
            "fail": self.fail,
            "failpercent": self.failpercent,
            "hardfail": self.hardfail,
            "warn": self.warn_threshold,
            "warnpercent": self.warn_percent,
        }


@dataclass(frozen=True)
class ImageVerdict:
    """One image against its golden. Numbers are None where the pixels could not be compared."""

    name: str
    passed: bool
    reason: str
    ref: str
    new: str
    max_error: float | None = None
    mean_error: float | None = None
    nfail: int | None = None
    fail_percent: float | None = None
    npixels: int | None = None
    max_at: tuple[int, int] | None = None
    max_channel: str | None = None
    nwarn: int | None = None
    warned: bool = False
    diff_images: tuple[str, ...] = ()


@dataclass(frozen=True)
class _Image:
    path: Path
    buf: ImageBuf
    width: int
    height: int
    channel_names: tuple[str, ...]
    alpha_channel: int


def _load(path: Path) -> _Image | str:
    """The image's pixels in their stored type, or why it cannot be read."""
    if not path.is_file():
        return f"missing: {path}"
    config = ImageSpec()
    # Straight-alpha PNGs must read back as stored: OIIO would otherwise multiply colour by alpha
    # and hide the dilated colour under zero alpha (README, "Output").
    config.attribute("oiio:UnassociatedAlpha", 1)
    image_input = ImageInput.open(str(path), config)
    if image_input is None:
        return f"unreadable: {path}: {oiio.geterror() or 'not an image OpenImageIO can read'}"
    try:
        spec = image_input.spec()
        pixels = image_input.read_image(oiio.UNKNOWN)
        if pixels is None:
            return f"unreadable: {path}: {image_input.geterror()}"
    finally:
        image_input.close()
    # Kept in the stored type (an 8-bit atlas stays 8-bit: a quarter of float's memory);
    # ImageBufAlgo.compare normalises integer types to 0..1 itself.
    pixels = pixels.reshape(spec.height, spec.width, spec.nchannels)
    return _Image(
        path=path,
        buf=ImageBuf(pixels),
        width=spec.width,
        height=spec.height,
        channel_names=tuple(spec.channelnames),
        alpha_channel=spec.alpha_channel,
    )


def _nonfinite_counts(image: _Image) -> tuple[int, int]:
    """(NaN count, Inf count) over all channels."""
    stats = ImageBufAlgo.computePixelStats(image.buf)
    return int(sum(stats.nancount)), int(sum(stats.infcount))


def _shape_mismatch(ref: _Image, new: _Image) -> str | None:
    if (ref.width, ref.height) != (new.width, new.height):
        return f"size differs: {ref.width}x{ref.height} in REF, {new.width}x{new.height} in NEW"
    if len(ref.channel_names) != len(new.channel_names):
        return (
            f"channel count differs: {len(ref.channel_names)} ({','.join(ref.channel_names)}) "
            f"in REF, {len(new.channel_names)} ({','.join(new.channel_names)}) in NEW"
        )
    return None


def _measure(ref: _Image, new: _Image, thresholds: Thresholds, name: str) -> ImageVerdict:
    """The verdict for two images of the same size and channel count (idiff's decision rule)."""
    reasons = []
    buffers = []
    for side, image in (("REF", ref), ("NEW", new)):
        nans, infs = _nonfinite_counts(image)
        if nans or infs:
            reasons.append(f"{side} has {nans} NaN and {infs} Inf values")
            # Compare what is left with the non-finite values zeroed, so every number stays finite.
            buffers.append(ImageBufAlgo.fixNonFinite(image.buf, oiio.NONFINITE_BLACK))
        else:
            buffers.append(image.buf)
    result = ImageBufAlgo.compare(*buffers, thresholds.fail, thresholds.warn_threshold)
    npixels = ref.width * ref.height
    nfail, nwarn = int(result.nfail), int(result.nwarn)
    fail_percent = 100.0 * nfail / npixels if npixels else 0.0
    max_error = float(result.maxerror)
    names = ref.channel_names
    max_channel = names[result.maxc] if 0 <= result.maxc < len(names) else None
    if nfail > thresholds.failpercent / 100.0 * npixels:
        reasons.append(
            f"{nfail} pixels ({fail_percent:.3g} %) over fail {thresholds.fail:g}, "
            f"more than failpercent {thresholds.failpercent:g} %"
        )
    if max_error > thresholds.hardfail:
        reasons.append(
            f"max error {max_error:.4g} at ({result.maxx}, {result.maxy}, {max_channel}) "
            f"over hardfail {thresholds.hardfail:g}"
        )
    passed = not reasons
    warned = passed and nwarn > thresholds.warn_percent / 100.0 * npixels
    if warned:
        reason = (
            f"warning: {nwarn} pixels ({100.0 * nwarn / npixels:.3g} %) over warn "
            f"{thresholds.warn_threshold:g}"
        )
    else:
        reason = "; ".join(reasons) or "within thresholds"
    return ImageVerdict(
        name=name,
        passed=passed,
        reason=reason,
        ref=str(ref.path),
        new=str(new.path),
        max_error=max_error,
        mean_error=float(result.meanerror),
        nfail=nfail,
        fail_percent=fail_percent,
        npixels=npixels,
        max_at=(int(result.maxx), int(result.maxy)),
        max_channel=max_channel,
        nwarn=nwarn,
        warned=warned,
    )


def _write_png(buf: ImageBuf, path: Path) -> None:
    if not buf.write(str(path), oiio.UINT8):
        raise CloudbakeError(f"cannot write the difference image: {buf.geterror()}", file=str(path))


def _write_diffs(ref: _Image, new: _Image, out_dir: Path, name: str, gain: float) -> list[Path]:
    """|REF − NEW| × gain, clamped to 0..1: colour in `name`-diff.png, alpha in -alpha-diff.png."""
    if "/" in name or "\\" in name or name in ("", ".", ".."):
        raise CloudbakeError(f"difference image name must be a plain file name, got {name!r}")
    nchannels = len(ref.channel_names)
    diff = ImageBuf(ImageSpec(ref.width, ref.height, nchannels, oiio.FLOAT))
    ImageBufAlgo.absdiff(diff, ref.buf, new.buf)
    diff = ImageBufAlgo.clamp(ImageBufAlgo.mul(diff, gain), 0.0, 1.0)
    out_dir.mkdir(parents=True, exist_ok=True)
    colour = [c for c in range(nchannels) if c != ref.alpha_channel][:3]
    written = []
    if colour:
        path = out_dir / f"{name}-diff.png"
        _write_png(ImageBufAlgo.channels(diff, tuple(colour)), path)
        written.append(path)
    if ref.alpha_channel >= 0:
        path = out_dir / f"{name}-alpha-diff.png"
        _write_png(ImageBufAlgo.channels(diff, (ref.alpha_channel,)), path)
        written.append(path)
    return written


def compare_images(
    ref_path: str | Path,
    new_path: str | Path,
    thresholds: Thresholds | None = None,
    *,
    name: str | None = None,
    diff_dir: str | Path | None = None,
    diff_name: str | None = None,
) -> ImageVerdict:
    """NEW against the golden REF; a missing, unreadable or differently shaped file fails.

    With diff_dir, difference images are written where any value differs (idiff's -od).
    """
    ref_path, new_path = Path(ref_path), Path(new_path)
    name = name or new_path.name
    thresholds = thresholds or Thresholds()
    ref, new = _load(ref_path), _load(new_path)
    problems = [side for side in (ref, new) if isinstance(side, str)]
    if problems:
        return ImageVerdict(name, False, "; ".join(problems), str(ref_path), str(new_path))
    mismatch = _shape_mismatch(ref, new)
    if mismatch:
        return ImageVerdict(name, False, mismatch, str(ref_path), str(new_path))
    verdict = _measure(ref, new, thresholds, name)
    if diff_dir is not None and verdict.max_error:
        written = _write_diffs(ref, new, Path(diff_dir), diff_name or new_path.name, DIFF_GAIN)
        verdict = replace(verdict, diff_images=tuple(str(path) for path in written))
    return verdict


def write_diff(
    ref_path: str | Path,
    new_path: str | Path,
    out_dir: str | Path,
    name: str,
    *,
    gain: float = DIFF_GAIN,
) -> list[Path]:
    """Write amplified |REF − NEW| images (colour, and alpha if any) as PNG; returns their paths."""
    ref, new = _load(Path(ref_path)), _load(Path(new_path))
    for side, path in ((ref, ref_path), (new, new_path)):
        if isinstance(side, str):
            raise CloudbakeError(f"cannot write a difference image: {side}", file=str(path))
    mismatch = _shape_mismatch(ref, new)
    if mismatch:
        raise CloudbakeError(f"cannot write a difference image: {mismatch}", file=str(new_path))
    return _write_diffs(ref, new, Path(out_dir), name, gain)
