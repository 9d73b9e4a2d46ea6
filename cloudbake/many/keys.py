"""The idempotence key of one asset's bake (README, "Baking many assets") and the options it
is made from.

key = sha256 of the input file's bytes' digest, the resolved options and cloudbake's version.
Every bake's report.json already records all three (`input.sha256`, `settings`,
`cloudbake.version`), so the key is recomputed from the report and the output stays
byte-identical to what `cloudbake bake` writes: a folder baked by hand with the same options
is recognised as up to date too.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from cloudbake import __version__
from cloudbake.config import BakeOptions, merge_layers, resolve_options


def layered_options(config: dict, *layers: dict) -> BakeOptions:
    """Defaults ← config document ← each layer in turn ({section: {key: value}}; a None
    value leaves the option to the layer below), checked by the config schema once."""
    return resolve_options(merge_layers(config, *layers))


def _digest(document: dict) -> str:
    text = json.dumps(document, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def bake_key(input_sha256: str, settings: dict, version: str = __version__) -> str:
    """The key from its three parts; `settings` as BakeOptions.settings() or a report has it."""
    # through JSON, so tuples and lists (options vs a report read back) give the same key
    settings = json.loads(json.dumps(settings, allow_nan=False))
    return _digest({"cloudbake": version, "input_sha256": input_sha256, "settings": settings})


def output_key(folder: str | Path) -> str | None:
    """The key a finished bake folder carries in its report.json; None if it has none."""
    try:
        report = json.loads((Path(folder) / "report.json").read_text(encoding="utf-8"))
        return bake_key(report["input"]["sha256"], report["settings"],
                        report["cloudbake"]["version"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
