"""Structural comparison of two atlas manifests (atlas.json): the first key path that differs.

Only what an engine reads to place and pick frames is compared; other keys (timings, achieved
errors, versions) may differ freely, and keys a newer manifest adds are tolerated.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from typing import Any

#: Per-component agreement required of frame directions and up vectors (unit vectors).
MANIFEST_VECTOR_ATOL = 1e-5

#: Agreement required of the 8-bit outputs' exposure factor (renderers round differently).
EXPOSURE_ATOL = 1e-3

_ABSENT = object()
_LAYOUT_KEYS = ("name", "convention", "cols", "rows")
_FRAME_EXACT_KEYS = ("name", "col", "row")
_FRAME_VECTOR_KEYS = ("direction", "up")


def _lookup(document: Any, dotted: str) -> Any:
    """document["a"]["b"] for "a.b", or _ABSENT where any step is missing."""
    node = document
    for key in dotted.split("."):
        if not isinstance(node, dict) or key not in node:
            return _ABSENT
        node = node[key]
    return node


def _show(value: Any) -> str:
    if value is _ABSENT:
        return "absent"
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= 60 else text[:57] + "..."


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _first_difference(ref: Any, new: Any, path: str, atol: float = 0.0) -> str | None:
    """The first path (depth first, keys sorted) where ref and new differ, with both values."""
    if isinstance(ref, dict) and isinstance(new, dict):
        for key in sorted(set(ref) | set(new)):
            found = _first_difference(
                ref.get(key, _ABSENT), new.get(key, _ABSENT), f"{path}.{key}", atol
            )
            if found:
                return found
        return None
    if isinstance(ref, list) and isinstance(new, list) and len(ref) == len(new):
        for index, (a, b) in enumerate(zip(ref, new, strict=True)):
            found = _first_difference(a, b, f"{path}[{index}]", atol)
            if found:
                return found
        return None
    if _is_number(ref) and _is_number(new):
        same = ref == new or (atol > 0.0 and math.isfinite(ref - new) and abs(ref - new) <= atol)
    else:
        same = type(ref) is type(new) and ref == new
    return None if same else f"{path}: {_show(ref)} in REF, {_show(new)} in NEW"


def _frame_names(manifest: dict) -> Any:
    frames = _lookup(manifest, "frames")
    return sorted(frames) if isinstance(frames, dict) else frames


def _frames_difference(ref: dict, new: dict) -> str | None:
    """TexturePacker part: the same frame names, each with the same `frame` rectangle."""
    names = _frame_names(ref), _frame_names(new)
    if not (isinstance(names[0], list) and isinstance(names[1], list)):
        return _first_difference(*names, "frames")
    only_ref = sorted(set(names[0]) - set(names[1]))
    only_new = sorted(set(names[1]) - set(names[0]))
    if only_ref or only_new:
        return f"frames: only in REF {_show(only_ref)}, only in NEW {_show(only_new)}"
    for name in names[0]:
        found = _first_difference(
            _lookup(ref["frames"][name], "frame"),
            _lookup(new["frames"][name], "frame"),
            f"frames.{name}.frame",
        )
        if found:
            return found
    return None


def _view_frames_difference(ref: dict, new: dict) -> str | None:
    """cloudbake.frames: same order, names and grid cells; directions and up within tolerance."""
    frames = _lookup(ref, "cloudbake.frames"), _lookup(new, "cloudbake.frames")
    if not (isinstance(frames[0], list) and isinstance(frames[1], list)):
        return _first_difference(*frames, "cloudbake.frames")
    if len(frames[0]) != len(frames[1]):
        return f"cloudbake.frames: {len(frames[0])} frames in REF, {len(frames[1])} in NEW"
    for index, (a, b) in enumerate(zip(*frames, strict=True)):
        for key in _FRAME_EXACT_KEYS + _FRAME_VECTOR_KEYS:
            atol = MANIFEST_VECTOR_ATOL if key in _FRAME_VECTOR_KEYS else 0.0
            found = _first_difference(
                _lookup(a, key), _lookup(b, key), f"cloudbake.frames[{index}].{key}", atol
            )
            if found:
                return found
    return None


def _image_names(manifest: dict) -> Any:
    images = _lookup(manifest, "cloudbake.images")
    return sorted(images) if isinstance(images, dict) else images


def _subtree_difference(ref: dict, new: dict, dotted: str, atol: float = 0.0) -> str | None:
    return _first_difference(_lookup(ref, dotted), _lookup(new, dotted), dotted, atol)


def _differences(ref: dict, new: dict) -> Iterator[str | None]:
    """Each compared part's first difference (or None), lazily, in report order."""
    yield _subtree_difference(ref, new, "meta.size")
    yield _frames_difference(ref, new)
    for key in _LAYOUT_KEYS:
        yield _subtree_difference(ref, new, f"cloudbake.layout.{key}")
    yield _view_frames_difference(ref, new)
    yield _subtree_difference(ref, new, "cloudbake.tile")
    yield _subtree_difference(ref, new, "cloudbake.model")
    yield _first_difference(_image_names(ref), _image_names(new), "cloudbake.images")
    yield _subtree_difference(ref, new, "cloudbake.images")  # alpha, colour space, bits
    yield _subtree_difference(ref, new, "cloudbake.exposure.factor", EXPOSURE_ATOL)


def manifest_difference(ref: dict, new: dict) -> str | None:
    """The first difference that matters to an engine, as "key.path: A in REF, B in NEW"."""
    return next((found for found in _differences(ref, new) if found), None)


def manifest_image_names(manifest: dict) -> list[str]:
    """The file names `cloudbake.images` lists (atlas.png, atlas.exr, ...), or none; and the
    depth and spread maps' (`cloudbake.maps.depth.images`, `maps.spread.images`, each
    cloud's where packed), compared alike."""
    names = _image_names(manifest)
    listed = [name for name in names if isinstance(name, str)] if isinstance(names, list) else []
    return listed + sorted(set(_depth_image_names(manifest)) - set(listed))


def _depth_image_names(manifest: dict) -> list[str]:
    section = _lookup(manifest, "cloudbake")
    if not isinstance(section, dict):
        return []
    clouds = section.get("clouds", [section])
    names: list[str] = []
    for cloud in clouds if isinstance(clouds, list) else []:
        for key in ("maps.depth.images", "maps.spread.images"):
            images = _lookup(cloud, key) if isinstance(cloud, dict) else None
            names += ([n for n in images if isinstance(n, str)] if isinstance(images, dict)
                      else [])
    return names
