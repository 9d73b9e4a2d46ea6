"""Bake options: defaults, a TOML config file, command-line overrides, one schema for all.

The config file and the command line are merged into one document (the command line wins) and
checked against `schemas/config.schema.json`, so both are validated by the same rules.
"""

from __future__ import annotations

import copy
import difflib
import logging
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path

from cloudbake.errors import CloudbakeError
from cloudbake.schemas import load_schema, validate
from cloudbake.shading.model import ModelParams
from cloudbake.views.layouts import DEFAULT_CONVENTION
from cloudbake.views.metrics import DEFAULT_ANGLE_TOLERANCE_DEG

log = logging.getLogger("cloudbake")

#: Where each option lives in the config file.
SECTIONS = ("bake", "view", "model")
#: Settings recorded only when a bake has --maps.
_ONLY_WITH_MAPS = ("maps", "maps_method")
#: Settings recorded only when given (a bake without them reports what it did before them).
_ONLY_WHEN_SET = ("texture", "vram_budget")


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
    convention: str = DEFAULT_CONVENTION
    frames: int | tuple[int, int] | str = "auto"
    directions: tuple[tuple[float, float, float], ...] = ()
    tile: int | str = "auto"
    angle_tolerance: float = DEFAULT_ANGLE_TOLERANCE_DEG
    max_atlas: int = 8192
    gutter: int = 8  #: texels each side of a frame's content, inside its cell
    supersample: int = 1
    format: tuple[str, ...] = ("png", "exr")
    alpha: str = "straight"
    method: str = "exact"
    pack: bool = False
    #: maps to bake beside the colour atlas ("six-way", "depth"); () for none. Depth is on by
    #: default: parallax halves the runtimes' error for a quarter more bake time at 10k
    #: particles here, a tenth at 100k (README, "Depth maps and parallax").
    maps: tuple[str, ...] = ("depth",)
    maps_method: str = "fast"  #: how the six-way maps' lights are computed: fast or exact
    default_radius: float = 0.5
    exposure: float | str = "auto"  #: "auto" or a factor for the PNG, preview and glTF colours
    skip_invalid: bool = False  #: bake the valid clouds and record the bad ones as skipped
    texture: tuple[str, ...] = ()  #: GPU texture files beside the atlas (textures/formats.py)
    vram_budget: float | None = None  #: MiB of video memory all the clouds' textures may take
    view: ViewOptions = field(default_factory=ViewOptions)
    model: ModelParams = field(default_factory=ModelParams)

    def settings(self) -> dict:
        """The options as a JSON-able document (the report's `settings`)."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _ONLY_WITH_MAPS and not self.maps:
                continue  # a bake without maps reports exactly what it did before they existed
            if f.name == "maps_method" and "six-way" not in self.maps:
                continue  # the six-way maps' method: nothing to say of a depth map alone
            if f.name in _ONLY_WHEN_SET and not value:
                continue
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
    source = str(path)
    document = read_toml(path, "config file")
    _check_keys(document, source)
    validate(document, "config", source=source)
    return document


def _check_keys(document: dict, source: str) -> None:
    """An unknown section or key is an error that suggests the nearest known one."""
    schema = load_schema("config")["properties"]
    for section, values in document.items():
        if section not in schema:
            raise CloudbakeError(f"unknown section [{section}]{_did_you_mean(section, schema)}",
                                 file=source)
        if not isinstance(values, dict):
            continue
        known = schema[section]["properties"]
        for key in values:
            if key not in known:
                raise CloudbakeError(
                    f"{section}.{key}: unknown key{_did_you_mean(key, known)}", file=source)


def _did_you_mean(word: str, known) -> str:
    close = difflib.get_close_matches(word, list(known), n=3, cutoff=0.6)
    close.sort(key=lambda k: sorted(k) != sorted(word))  # a transposition first (tiel: tile)
    return f"; did you mean {close[0]!r}?" if close else f" (known: {', '.join(known)})"


class OptionError(CloudbakeError):
    """Options that contradict each other; `key` names the option at fault (section.key)."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(message, file=None)


#: Layouts whose grid is square (N×N frames): COLSxROWS is for latlong only.
SQUARE_LAYOUTS = ("hemi-octahedral", "octahedral")


def check_combinations(merged: dict) -> None:
    """Raise OptionError for options that contradict each other; warn (logging) about options
    that have no effect with the others given. `merged` is the config document with the
    command line on top, before defaults, so it holds only what the user asked for."""
    bake, view, model = (merged.get(s, {}) for s in SECTIONS)
    layout = bake.get("layout", BakeOptions.layout)
    phase = model.get("phase", ModelParams.named(model.get("model", "harris")).phase)
    if model.get("g", 0.0) != 0.0 and phase != "henyey-greenstein":  # 0: no asymmetry
        raise OptionError("model.g", f"g applies only with phase henyey-greenstein, not {phase}; "
                          "add --phase henyey-greenstein or drop --g")
    frames = bake.get("frames")
    if isinstance(frames, list) and layout != "latlong":
        raise OptionError("bake.frames", f"COLSxROWS applies to the latlong layout; {layout} "
                          "grids are square: give N (N×N frames)")
    if layout == "explicit" and frames not in (None, "auto"):
        raise OptionError("bake.frames", "the explicit layout takes its frames from "
                          "bake.directions; drop --frames")
    if layout == "explicit" and not bake.get("directions"):
        raise OptionError("bake.layout", "layout 'explicit' needs bake.directions in the "
                          "config file")
    tile = bake.get("tile")
    if isinstance(tile, int) and tile & (tile - 1):
        log.warning("warning: --tile %d is not a power of two: mip levels stop where the tile "
                    "stops halving evenly (%d or %d keep them all)", tile,
                    1 << (tile.bit_length() - 1), 1 << tile.bit_length())
    _warn_ignored(bake, view, layout)


def _warn_ignored(bake: dict, view: dict, layout: str) -> None:
    if "angle_tolerance" in bake and (bake.get("frames", "auto") != "auto"
                                      or layout == "explicit"):
        log.warning("warning: --angle-tolerance has no effect: the frames are given")
    if "convention" in bake and layout in ("latlong", "explicit"):
        log.warning("warning: --convention has no effect on the %s layout (it orients the "
                    "octahedral maps)", layout)
    if "alpha" in bake and "png" not in bake.get("format", ["png"]):
        log.warning("warning: --alpha has no effect without png in --format (the EXR is "
                    "always premultiplied)")
    if view and bake.get("tile", "auto") != "auto":
        given = " and ".join("--" + key.replace("_", "-") for key in sorted(view))
        log.warning("warning: %s: no effect, --tile is given (the view sizes tiles only with "
                    "--tile auto)", given)


def merge_layers(config: dict | None, *layers: dict | None) -> dict:
    """The config document with each layer ({section: {key: value}}) on top in turn; a None
    value leaves the option to the layer below. `config` is not changed."""
    merged = copy.deepcopy(config or {})
    for layer in layers:
        for section, values in (layer or {}).items():
            for key, value in values.items():
                if value is not None:
                    merged.setdefault(section, {})[key] = value
    return merged


def resolve_options(config: dict | None = None, overrides: dict | None = None) -> BakeOptions:
    """Defaults ← config document ← overrides ({section: {key: value}}, None values ignored)."""
    merged = merge_layers(config, overrides)
    validate(merged, "config", source="options")
    check_combinations(merged)
    bake = dict(merged.get("bake", {}))
    if "format" in bake:
        bake["format"] = tuple(bake["format"])
    if "maps" in bake:
        bake["maps"] = tuple(bake["maps"])
    if "texture" in bake:
        bake["texture"] = tuple(dict.fromkeys(bake["texture"]))  # each format once, in order
    if "prims" in bake:
        bake["prims"] = tuple(bake["prims"])
    if isinstance(bake.get("frames"), list):
        bake["frames"] = tuple(bake["frames"])
    if "directions" in bake:
        bake["directions"] = tuple(tuple(float(c) for c in d) for d in bake["directions"])
    return BakeOptions(
        **bake,
        view=ViewOptions(**merged.get("view", {})),
        model=ModelParams.named(**merged.get("model", {})),
    )
