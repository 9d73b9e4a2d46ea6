"""Verdicts as one JSON document (`--json`) and as a table a person reads in a CI log."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

from cloudbake.compare.bakes import BakeVerdict
from cloudbake.compare.images import ImageVerdict, Thresholds

_HEADER = ("image", "max error", "mean error", "> fail", "% > fail", "verdict")


def _jsonable(value: Any) -> Any:
    """Tuples as lists, so the document round-trips through json unchanged."""
    if isinstance(value, dict):
        return {key: _jsonable(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(item) for item in value]
    return value


def _word(passed: bool, warned: bool = False) -> str:
    return "FAIL" if not passed else "WARN" if warned else "PASS"


def _image_dict(verdict: ImageVerdict) -> dict:
    return {"verdict": _word(verdict.passed, verdict.warned).lower(), **_jsonable(asdict(verdict))}


def _images(verdict: ImageVerdict | BakeVerdict) -> list[ImageVerdict]:
    if isinstance(verdict, ImageVerdict):
        return [verdict]
    return [image for cloud in verdict.clouds for image in cloud.images]


def _warned(verdict: ImageVerdict | BakeVerdict) -> bool:
    return verdict.passed and any(image.warned for image in _images(verdict))


def verdict_to_dict(
    verdict: ImageVerdict | BakeVerdict, thresholds: Thresholds | None = None
) -> dict:
    """One JSON-ready document: kind, passed, verdict (pass/warn/fail), thresholds, details."""
    if isinstance(verdict, ImageVerdict):
        document = {"kind": "image", **_image_dict(verdict)}
        if thresholds is not None:
            document["thresholds"] = thresholds.to_dict()
        return document
    return {
        "kind": "bake",
        "verdict": _word(verdict.passed, _warned(verdict)).lower(),
        "passed": verdict.passed,
        "ref": verdict.ref,
        "new": verdict.new,
        "thresholds": (thresholds or verdict.thresholds).to_dict(),
        "problems": list(verdict.problems),
        "clouds": [
            {
                "name": cloud.name,
                "passed": cloud.passed,
                "problems": list(cloud.problems),
                "images": [_image_dict(image) for image in cloud.images],
            }
            for cloud in verdict.clouds
        ],
    }


def _number(value: float | int | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _row(image: ImageVerdict) -> tuple[str, ...]:
    word = _word(image.passed, image.warned)
    return (
        image.name,
        _number(image.max_error, ".6f"),
        _number(image.mean_error, ".6f"),
        _number(image.nfail, "d"),
        _number(image.fail_percent, ".4f"),
        word if word == "PASS" else f"{word}  {image.reason}",
    )


def format_table(verdict: ImageVerdict | BakeVerdict, thresholds: Thresholds | None = None) -> str:
    """Per image: largest and mean difference, pixels over `fail` (count, %), verdict; then
    every problem that is not an image's, and the overall verdict."""
    rows = [_HEADER] + [_row(image) for image in _images(verdict)]
    widths = [max(len(row[column]) for row in rows) for column in range(len(_HEADER) - 1)]
    lines = []
    for row in rows if len(rows) > 1 else []:  # no images compared: no empty table
        cells = [row[0].ljust(widths[0])]
        cells += [cell.rjust(width) for cell, width in zip(row[1:-1], widths[1:], strict=True)]
        lines.append("  ".join(cells + [row[-1]]).rstrip())
    if isinstance(verdict, BakeVerdict):
        thresholds = thresholds or verdict.thresholds
        lines += [f"problem: {problem}" for problem in verdict.problems]
        lines += [f"problem: {p}" for cloud in verdict.clouds for p in cloud.problems]
        failed = sum(not cloud.passed for cloud in verdict.clouds)
        summary = f"{failed} of {len(verdict.clouds)} clouds failed"
    else:
        summary = verdict.name
    limits = ""
    if thresholds is not None:
        limits = (
            f" (fail {thresholds.fail:g}, failpercent {thresholds.failpercent:g} %, "
            f"hardfail {thresholds.hardfail:g})"
        )
    lines.append(f"{_word(verdict.passed, _warned(verdict))}: {summary}{limits}")
    return "\n".join(lines)
