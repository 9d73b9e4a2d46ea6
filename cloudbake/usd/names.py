"""File-safe, unique names for clouds (output folders) and lights (primvar names)."""

from __future__ import annotations

import re

_UNSAFE = re.compile(r"[^A-Za-z0-9_]")
#: Names Windows refuses as file names, whatever the extension.
_RESERVED = {"con", "prn", "aux", "nul"} | {f"{p}{i}" for p in ("com", "lpt") for i in range(1, 10)}


def file_safe(name: str, fallback: str) -> str:
    """`name` as an ASCII identifier, usable as a folder name and inside a USD property name."""
    safe = _UNSAFE.sub("_", name) or fallback
    if safe[0].isdigit():
        safe = "_" + safe
    if safe.lower() in _RESERVED:
        safe += "_"
    return safe


def unique_names(names: list[str], fallback: str) -> list[str]:
    """File-safe names, unique ignoring case; later duplicates get `_2`, `_3`, … in order."""
    taken: set[str] = set()
    result = []
    for name in names:
        base = file_safe(name, fallback)
        candidate, suffix = base, 2
        # Case-insensitive: "Cloud" and "cloud" are one folder on macOS and Windows.
        while candidate.lower() in taken:
            candidate, suffix = f"{base}_{suffix}", suffix + 1
        taken.add(candidate.lower())
        result.append(candidate)
    return result
