"""Which GPU textures of a bake (`--texture`) the page may load, each checked before anything is
served: present, the atlas' size, its whole chain in the file, the block format its manifest
entry says (README, "Looking at a bake"). The page picks among them by what the browser's
WebGL samples (static/textures.js).
"""

from __future__ import annotations

from pathlib import Path

from cloudbake.atlas.gpu import COLOUR_STEM
from cloudbake.atlas.sixway import NEGATIVE, POSITIVE
from cloudbake.errors import CloudbakeError
from cloudbake.textures.dds import dds_header
from cloudbake.textures.formats import (
    FORMATS,
    TEXTURE_NAMES,
    astc_format,
    parse_block,
    texture_file,
)
from cloudbake.textures.ktx2 import ktx2_header

#: `view --texture`: the plain image (atlas.png, else atlas.exr), one format, or auto (the
#: first of AUTO_ORDER the bake has and the browser samples: BC7 measured best, then ASTC 6×6,
#: then UASTC, which transcodes anywhere).
AUTO_ORDER = ("ktx2-bc7", "dds-bc7", "ktx2-astc", "ktx2-uastc")
VIEW_TEXTURES = ("png", "auto", *TEXTURE_NAMES)


def _checked(folder: Path, name: str, entry: dict, manifest: dict) -> str:
    """`name`, once it is there and holds the texture its manifest entry declares."""
    path = folder / name
    fmt = FORMATS[entry["format"]]
    if fmt.codec == "astc" and "block" in entry:  # the footprint --vram-budget chose
        fmt = astc_format(parse_block(entry["block"]))
    if not path.is_file():
        raise CloudbakeError(f"the manifest declares this {fmt.name} texture, which is missing "
                             f"(bake with --texture {fmt.name} again)", file=str(path))
    data = path.read_bytes()
    try:
        header = dds_header(data) if fmt.container == "dds" else ktx2_header(data)
    except ValueError as exc:
        raise CloudbakeError(f"cannot read the {fmt.name} texture: {exc}", file=str(path)) from None
    srgb = entry["color_space"] == "sRGB"
    want = (fmt.dxgi_srgb if srgb else fmt.dxgi_linear) if fmt.container == "dds" else (
        fmt.vk_srgb if srgb else fmt.vk_linear)
    size = manifest["meta"]["size"]
    levels = manifest["cloudbake"]["textures"]["levels"]
    problem = (
        f"it is {header['width']}×{header['height']}, the atlas {size['w']}×{size['h']}"
        if (header["width"], header["height"]) != (size["w"], size["h"]) else
        f"it has {header['levels']} levels, the manifest {levels}" if header["levels"] != levels
        else f"its format is {header['format']}, not {want} ({fmt.name}, {entry['color_space']})"
        if header["format"] != want else
        f"it is cut short: {len(data)} bytes of {header['bytes']}"
        if len(data) < header["bytes"] else None)
    if problem:
        raise CloudbakeError(f"the {fmt.name} texture does not match its manifest: {problem} "
                             "(bake it again)", file=str(path))
    return name


def texture_files(path: Path, manifest: dict, choice: str, sixway: bool) -> dict[str, dict]:
    """The texture files the page may load for the manifest at `path`, each checked: format →
    {image, sixway (the two maps, or None)}; none for "png"; CloudbakeError where `choice`
    names a format the bake has no texture of."""
    if choice not in VIEW_TEXTURES:
        raise CloudbakeError(f"unknown texture {choice!r}; known: {', '.join(VIEW_TEXTURES)}")
    if choice == "png":
        return {}
    declared = manifest["cloudbake"].get("textures", {}).get("files", {})
    formats = {e["format"] for e in declared.values()}
    names = [choice] if choice != "auto" else [n for n in AUTO_ORDER if n in formats]
    if choice != "auto" and choice not in formats:
        raise CloudbakeError(f"this bake has no {choice} texture (bake it with --texture "
                             f"{choice}, or view it with --texture png)", file=str(path))
    out = {}
    for name in names:
        stems = (COLOUR_STEM, POSITIVE, NEGATIVE) if sixway else (COLOUR_STEM,)
        files = [texture_file(stem, FORMATS[name]) for stem in stems]
        for file in files:
            if file not in declared:
                raise CloudbakeError(f"the manifest declares no {file} for --texture {name}",
                                     file=str(path))
            _checked(path.parent, file, declared[file], manifest)
        out[name] = {"image": files[0], "sixway": tuple(files[1:]) or None}
    return out
