"""The atlas manifest, `atlas.json` (README, "Output"; schemas/manifest.schema.json).

Two parts: TexturePacker "JSON Hash" `frames`/`meta` that sprite loaders read as they are, and
a `cloudbake` section with everything an impostor shader needs and nothing it must guess.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from cloudbake import __version__
from cloudbake.atlas.layout import AtlasLayout, Rect
from cloudbake.scene import Light
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import frame_up
from cloudbake.views.layouts import Layout
from cloudbake.views.metrics import Coverage, TileChoice

SCHEMA_VERSION = 2  #: 2: the exposure of the 8-bit outputs (cloudbake.exposure)
#: Decimal places kept for every float, so that manifests are byte-stable across runs.
FLOAT_DIGITS = 6
IMAGE_FORMATS = ("png", "exr")
BLEND_RULE = (
    "g = direction_to_grid(view); base = clamp(floor(g), 0, (cols-2, rows-2)); (u, v) = g - "
    "base; frames base, base + ((1, 0) if u > v else (0, 1)), base + (1, 1) with weights "
    "(min(1-u, 1-v), |u-v|, min(u, v)) (Amplify Impostors); explicit: nearest frame"
)


def rounded(value: float, digits: int = FLOAT_DIGITS) -> float:
    """The rounding policy of every JSON record cloudbake writes (manifests and reports):
    `digits` decimal places (FLOAT_DIGITS unless a record says otherwise), -0.0 as 0.0."""
    return round(float(value), digits) + 0.0


_round = rounded


def _vector(values) -> list[float]:
    return [_round(v) for v in np.asarray(values, dtype=np.float64).ravel()]


def _rect(x: int, y: int, w: int, h: int) -> dict:
    return {"x": int(x), "y": int(y), "w": int(w), "h": int(h)}


def _packer_frames(atlas: AtlasLayout) -> dict:
    """TexturePacker JSON-Hash frames: the content rect of every frame, row-major."""
    frames = {}
    for row, col in atlas.cells():
        x, y, w, h = atlas.content_rect(row, col)
        frames[atlas.frame_name(row, col)] = {
            "frame": _rect(x, y, w, h),
            "rotated": False,
            "trimmed": False,
            "spriteSourceSize": _rect(0, 0, w, h),
            "sourceSize": {"w": w, "h": h},
        }
    return frames


def _frame_records(layout: Layout, atlas: AtlasLayout) -> list[dict]:
    directions = layout.frame_directions()
    records = []
    for row, col in atlas.cells():
        d = directions[row, col]
        records.append(
            {
                "name": atlas.frame_name(row, col),
                "col": col,
                "row": row,
                "direction": _vector(d),
                "up": _vector(frame_up(d)),
            }
        )
    return records


def _images(formats: Sequence[str], alpha: str) -> dict:
    described = {
        "png": ("atlas.png", {"alpha": alpha, "color_space": "sRGB", "bits": 8}),
        "exr": (
            "atlas.exr",
            {"alpha": "premultiplied", "color_space": "linear", "pixel_type": "half"},
        ),
    }
    return dict(described[f] for f in formats)


def _model(model: ModelParams) -> dict:
    return {k: _round(v) if isinstance(v, float) else v for k, v in model.to_dict().items()}


#: `cloudbake` entries every cloud of one bake shares; a packed manifest holds them once.
SHARED_KEYS = ("schema_version", "images", "lights", "model")
#: Joins a cloud's name and its frame's name into a packed manifest's frame key.
PACKED_SEPARATOR = "/"


def shared_section(
    *,
    lights: Sequence[Light],
    model: ModelParams,
    alpha: str = "straight",
    formats: Sequence[str] = IMAGE_FORMATS,
) -> dict:
    """The `cloudbake` entries of SHARED_KEYS: the same for every cloud of a bake."""
    if not formats or any(f not in IMAGE_FORMATS for f in formats):
        raise ValueError(f"formats must be drawn from {IMAGE_FORMATS}, not {formats}")
    return {
        "schema_version": SCHEMA_VERSION,
        "images": _images(formats, alpha),
        "lights": [
            {
                "name": light.name,
                "path": light.path,
                "direction": _vector(light.direction),
                "color": _vector(light.color),
            }
            for light in lights
        ],
        "model": _model(model),
    }


def cloud_section(
    *,
    cloud_name: str,
    cloud_prim: str,
    centre: np.ndarray,
    radius: float,
    layout: Layout,
    atlas: AtlasLayout,
    tile: TileChoice,
    coverage: Coverage,
    angle_tolerance_deg: float,
    supersample: int = 1,
    source_up_axis: str = "Y",
    source_meters_per_unit: float = 1.0,
) -> dict:
    """The `cloudbake` entries of one cloud: its grid, frames, bounds, tolerances, errors."""
    if (layout.cols, layout.rows) != (atlas.cols, atlas.rows):
        raise ValueError("layout and atlas disagree on the grid size")
    return {
        "cloud": {"name": cloud_name, "prim": cloud_prim},
        "layout": {
            "name": layout.name,
            "convention": layout.convention,
            "cols": layout.cols,
            "rows": layout.rows,
            "frame_rule": layout.frame_rule,
            "covers": layout.covers_text,
            "blend": BLEND_RULE,
        },
        "tile": {
            "cell": atlas.cell,
            "gutter": atlas.gutter,
            "content": atlas.content,
            "supersample": int(supersample),
            "mip_levels": atlas.mip_levels,
            "uv_clamp": atlas.mip_levels == 0,
        },
        "frames": _frame_records(layout, atlas),
        "bounds": {
            "centre": _vector(centre),
            "radius": _round(radius),
            "units": "m",
            "up_axis": "Y",
            "source_up_axis": source_up_axis,
            "source_meters_per_unit": _round(source_meters_per_unit),
        },
        "tolerances": {
            "angle_deg": _round(angle_tolerance_deg),
            "near_distance": _round(tile.near_distance),
            "screen_height": int(tile.screen_height),
            "fov_deg": _round(tile.fov_deg),
            "max_atlas": int(tile.max_atlas),
        },
        "errors": {
            "angular_coverage_deg": _round(coverage.nearest_deg),
            "blend_coverage_deg": _round(coverage.blend_deg),
            "method": coverage.method,
            "required_texels": _round(tile.required_texels),
            "zoom_error": _round(tile.zoom_error),
            "clamped": bool(tile.clamped),
        },
    }


def _meta(formats: Sequence[str], width: int, height: int) -> dict:
    return {
        "app": "cloudbake",
        "version": __version__,
        "image": "atlas.png" if "png" in formats else "atlas.exr",
        "size": {"w": int(width), "h": int(height)},
        "scale": "1",
        "format": "RGBA8888",
    }


#: The keywords of build_manifest that go to shared_section; the rest go to cloud_section.
_SHARED_ARGS = ("lights", "model", "alpha", "formats")


def build_manifest(**keywords) -> dict:
    """The manifest of one cloud's bake, as a JSON-ready dict (floats rounded, stable).

    `keywords`: those of shared_section (lights, model, alpha, formats) and of cloud_section
    (the cloud, its bounds, layout, atlas and errors).
    """
    shared_args = {k: keywords.pop(k) for k in _SHARED_ARGS if k in keywords}
    shared = shared_section(**shared_args)
    section = cloud_section(**keywords)
    atlas = keywords["atlas"]
    return {
        "frames": _packer_frames(atlas),
        "meta": _meta(shared_args.get("formats", IMAGE_FORMATS), atlas.width, atlas.height),
        "cloudbake": {**shared, **section},
    }


def is_packed(manifest: dict) -> bool:
    """True for a `--pack` manifest (several clouds, `cloudbake.clouds`)."""
    return "clouds" in manifest["cloudbake"]


def _offset(rect: dict, x0: int, y0: int) -> dict:
    return _rect(rect["x"] + x0, rect["y"] + y0, rect["w"], rect["h"])


def build_packed_manifest(manifests: Sequence[dict], regions: Sequence[Rect], size: tuple[int, int],
                          method: str) -> dict:
    """One manifest for several clouds' manifests whose atlases sit at `regions` of a packed
    atlas of `size` (w, h): frames keyed `<cloud>/<frame>`, shared entries once."""
    if not manifests or len(manifests) != len(regions):
        raise ValueError("one region per manifest, and at least one manifest")
    first = manifests[0]["cloudbake"]
    frames, clouds = {}, []
    for manifest, (x0, y0, w, h) in zip(manifests, regions, strict=True):
        section = manifest["cloudbake"]
        if any(section[k] != first[k] for k in SHARED_KEYS):
            raise ValueError(f"{section['cloud']['prim']} differs in {SHARED_KEYS} from the rest")
        if manifest["meta"]["size"] != {"w": w, "h": h}:
            raise ValueError(f"{section['cloud']['prim']}: its region is not its atlas' size")
        prefix = section["cloud"]["name"] + PACKED_SEPARATOR
        entry = {k: v for k, v in section.items() if k not in SHARED_KEYS}
        entry["region"] = _rect(x0, y0, w, h)
        entry["frames"] = [dict(f, name=prefix + f["name"]) for f in section["frames"]]
        for name, record in manifest["frames"].items():
            frames[prefix + name] = dict(record, frame=_offset(record["frame"], x0, y0))
        clouds.append(entry)
    meta = dict(manifests[0]["meta"], size={"w": int(size[0]), "h": int(size[1])})
    shared = {k: first[k] for k in SHARED_KEYS}
    return {"frames": frames, "meta": meta,
            "cloudbake": {**shared, "packing": {"method": method}, "clouds": clouds}}


def packed_cloud(manifest: dict, cloud: str) -> dict:
    """The entry of `cloudbake.clouds` whose name or prim path is `cloud`."""
    entries = manifest["cloudbake"]["clouds"]
    for entry in entries:
        if cloud in (entry["cloud"]["name"], entry["cloud"]["prim"]):
            return entry
    names = ", ".join(e["cloud"]["name"] for e in entries)
    raise KeyError(f"no cloud {cloud!r} in this packed manifest; it holds {names}")


def unpack_manifest(manifest: dict, cloud: str) -> dict:
    """The manifest `cloud` would have had if baked alone (rects relative to its region)."""
    entry = packed_cloud(manifest, cloud)
    x0, y0, w, h = (entry["region"][k] for k in ("x", "y", "w", "h"))
    prefix = entry["cloud"]["name"] + PACKED_SEPARATOR
    frames = {}
    for record in entry["frames"]:
        packed = manifest["frames"][record["name"]]
        own = record["name"][len(prefix):]
        frames[own] = dict(packed, frame=_offset(packed["frame"], -x0, -y0))
    section = {k: v for k, v in entry.items() if k != "region"}
    section["frames"] = [dict(f, name=f["name"][len(prefix):]) for f in entry["frames"]]
    shared = {k: manifest["cloudbake"][k] for k in SHARED_KEYS}
    return {"frames": frames, "meta": dict(manifest["meta"], size={"w": w, "h": h}),
            "cloudbake": {**shared, **section}}


def manifest_text(manifest: dict) -> str:
    """The manifest as written: JSON, indent 2, keys sorted, trailing newline."""
    return json.dumps(manifest, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def write_manifest(path: str | Path, manifest: dict) -> None:
    Path(path).write_text(manifest_text(manifest), encoding="utf-8")


def validate_manifest(manifest: dict) -> None:
    """Raise jsonschema.ValidationError unless the manifest matches the schema."""
    import jsonschema

    from cloudbake.schemas import load_schema

    jsonschema.Draft202012Validator(load_schema("manifest")).validate(manifest)
