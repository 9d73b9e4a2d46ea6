"""Bake options: defaults, a TOML config file, command-line overrides, one schema for all.

The config file and the command line are merged into one document (the command line wins) and
checked against `schemas/config.schema.json`, so both are validated by the same rules.
"""

from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path

from cloudbake.errors import CloudbakeError
from cloudbake.schemas import validate
from cloudbake.shading.model import ModelParams

#: Where each option lives in the config file.
SECTIONS = ("bake", "view", "model")


@dataclass(frozen=True)
class ViewOptions:
    """How the impostors will be seen; Harris's zoom rule sizes tiles from these."""

    near_distance: float | None = None  #: metres; None: 8 bounding radii
    screen_height: int = 1080
    fov: float = 60.0  #: vertical, degrees


@dataclass(frozen=True)
class BakeOptions:
    prims: tuple[str, ...] = ()
    time: float | None = None
    layout: str = "hemi-octahedral"
    convention: str | None = None  #: None: the layout's default convention
    frames: int | tuple[int, int] | str = "auto"
    directions: tuple[tuple[float, float, float], ...] = ()
    tile: int | str = "auto"
    angle_tolerance: float | None = None  #: None: the metric's documented default
    max_atlas: int = 8192
    gutter: int = 8  #: texels each side of a frame's content, inside its cell
    supersample: int = 1
    format: tuple[str, ...] = ("png", "exr")
    alpha: str = "straight"
    method: str = "exact"
    pack: bool = False
    default_radius: float = 0.5
    view: ViewOptions = field(default_factory=ViewOptions)
    model: ModelParams = field(default_factory=ModelParams)

    def settings(self) -> dict:
        """The options as a JSON-able document (the report's `settings`)."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "view":
                value = {v.name: getattr(value, v.name) for v in fields(ViewOptions)}
            elif f.name == "model":
                value = value.to_dict()
            elif isinstance(value, tuple):
                value = [list(v) if isinstance(v, tuple) else v for v in value]
            out[f.name] = value
        return out


def read_toml(path: str | Path, what: str) -> dict:
    """A TOML file as nested dicts; `what` names the kind of file in the errors."""
    source = str(path)
    try:
        return tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CloudbakeError(f"{what} not found", file=source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CloudbakeError(f"cannot read {what} ({exc})", file=source) from None
    except tomllib.TOMLDecodeError as exc:
        raise CloudbakeError(f"not valid TOML ({exc})", file=source) from None


def load_config(path: str | Path) -> dict:
    """Read and validate a TOML config file; the document as nested dicts."""
    document = read_toml(path, "config file")
    validate(document, "config", source=str(path))
    return document


def resolve_options(config: dict | None = None, overrides: dict | None = None) -> BakeOptions:
    """Defaults ← config document ← overrides ({section: {key: value}}, None values ignored)."""
    merged = copy.deepcopy(config or {})
    for section, values in (overrides or {}).items():
        for key, value in values.items():
            if value is not None:
                merged.setdefault(section, {})[key] = value
    validate(merged, "config", source="options")
    bake = dict(merged.get("bake", {}))
    if "format" in bake:
        bake["format"] = tuple(bake["format"])
    if "prims" in bake:
        bake["prims"] = tuple(bake["prims"])
    if isinstance(bake.get("frames"), list):
        bake["frames"] = tuple(bake["frames"])
    if "directions" in bake:
        bake["directions"] = tuple(tuple(float(c) for c in d) for d in bake["directions"])
    if bake.get("layout") == "explicit" and not bake.get("directions"):
        raise CloudbakeError("layout 'explicit' needs bake.directions in the config file")
    return BakeOptions(
        **bake,
        view=ViewOptions(**merged.get("view", {})),
        model=ModelParams.named(**merged.get("model", {})),
    )
