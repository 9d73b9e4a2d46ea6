"""The JSON Schemas in `schemas/`: where they live and how documents are checked against them."""

from __future__ import annotations

import functools
import json
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

import jsonschema

from cloudbake.errors import CloudbakeError

#: A wheel carries them as package resources (cloudbake/schemas/, pyproject's force-include);
#: a source checkout, and so the editable install, has them at the repository's top.
_CHECKOUT = Path(__file__).resolve().parent.parent / "schemas"


def schema_path(name: str) -> Traversable:
    """The one place a schema is found: the package's resources, else the checkout's."""
    filename = f"{name}.schema.json"
    packaged = resources.files("cloudbake").joinpath("schemas", filename)
    for path in (packaged, _CHECKOUT / filename):
        if path.is_file():
            return path
    raise FileNotFoundError(f"schema {name!r} not in cloudbake's resources nor in {_CHECKOUT}")


@functools.cache
def load_schema(name: str) -> dict:
    return json.loads(schema_path(name).read_text(encoding="utf-8"))


def validation_errors(document: object, name: str) -> list[str]:
    """Every way `document` breaks schema `name`, as 'key.path: message' lines."""
    validator = jsonschema.Draft202012Validator(load_schema(name))
    lines = []
    for error in sorted(validator.iter_errors(document), key=lambda e: list(map(str, e.path))):
        where = ".".join(str(p) for p in error.absolute_path) or "(top level)"
        lines.append(f"{where}: {error.message}")
    return lines


def validate(document: object, name: str, *, source: str) -> None:
    """Raise CloudbakeError naming `source` and the first offending key."""
    errors = validation_errors(document, name)
    if errors:
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise CloudbakeError(f"{errors[0]}{more}", file=source)
