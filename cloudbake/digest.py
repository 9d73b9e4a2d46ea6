"""The sha256 of an input file: what report.json records as `input.sha256` and what
bake-many's key is made from (one function, so the two can never disagree)."""

from __future__ import annotations

import hashlib
from pathlib import Path


def input_digest(path: str | Path) -> str:
    """The file's sha256 as hex, read in blocks (a large .usdc is never held whole)."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
