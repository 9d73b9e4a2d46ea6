"""What a bake folder holds, checked before anything is served: its manifests and images.

A folder is a bake when it holds `atlas.json` (a `--pack` bake, or one cloud's folder) or
sub-folders that do (one per cloud). Every manifest must pass schemas/manifest.schema.json and
have the image the page reads beside it: `atlas.png` where the bake wrote one (what engines
ship, decoded by the browser), else `atlas.exr`. A six-way bake (`--maps six-way`, declared in
`cloudbake.maps`) also has its two maps read: the EXRs where the bake wrote them (half float,
nothing clipped; the browser would decode a 16-bit PNG to 8 bits), else the PNGs; a bake with
a depth map (`--maps depth`) has it read for parallax blending, depth.exr before depth.png, and
it must be tiled as the atlas is. The GPU textures (`--texture`) that `view --texture` may
load instead are checked by view/textures.py.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from cloudbake.atlas.depth import check_depth_file
from cloudbake.atlas.manifest import is_packed, validate_manifest
from cloudbake.atlas.sixway import NEGATIVE, POSITIVE
from cloudbake.errors import CloudbakeError
from cloudbake.tolerances import UP_FALLBACK_DEG
from cloudbake.view.textures import texture_files
from cloudbake.views.camera import FALLBACK_UP

MANIFEST = "atlas.json"


@dataclass(frozen=True)
class Atlas:
    """One manifest and the image the page samples, as paths relative to the bake folder."""

    manifest: str
    image: str
    clouds: tuple[str, ...]
    #: The six-way maps (positive, negative) where every cloud of the manifest declares them.
    sixway: tuple[str, str] | None = None
    #: The depth map (parallax.glsl) where every cloud of the manifest declares one.
    depth: str | None = None
    #: The spread map beside it (volumetric parallax) where every cloud declares one.
    spread: str | None = None
    #: The GPU textures the page may load instead (view/textures.py): format → {image, sixway}.
    textures: dict[str, dict] = field(default_factory=dict)


@dataclass(frozen=True)
class BakeFolder:
    root: Path
    atlases: tuple[Atlas, ...]
    texture: str = "png"  #: what the page draws from (view --texture)

    def files(self) -> list[str]:
        """Every file of the bake the page may fetch (relative, forward slashes)."""
        files = {a.manifest for a in self.atlases} | {a.image for a in self.atlases}
        files |= {a.depth for a in self.atlases if a.depth}
        files |= {a.spread for a in self.atlases if a.spread}
        files |= {f for a in self.atlases for t in a.textures.values()
                  for f in (t["image"], *(t["sixway"] or ()))}
        return sorted(files.union(*(a.sixway or () for a in self.atlases)))

    def relightable(self) -> bool:
        """True where at least one atlas has six-way maps (the page's sun control)."""
        return any(a.sixway for a in self.atlases)


def _manifest_paths(root: Path) -> list[Path]:
    if (root / MANIFEST).is_file():
        return [root / MANIFEST]
    return sorted(p for p in root.glob(f"*/{MANIFEST}") if p.is_file())


def _load(path: Path) -> dict:
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CloudbakeError(f"cannot read the manifest: {exc}", file=str(path)) from None
    import jsonschema

    try:
        validate_manifest(manifest)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path) or "(top level)"
        raise CloudbakeError(f"manifest fails its schema at {where}: {exc.message}",
                             file=str(path)) from None
    return manifest


def _present(path: Path, manifest: dict, name: str, what: str) -> str:
    """`name`, which the manifest at `path` lists as `what`; CloudbakeError if it is missing."""
    if not (path.parent / name).is_file():
        prim = None if is_packed(manifest) else manifest["cloudbake"]["cloud"]["prim"]
        raise CloudbakeError(f"the manifest {what} {name}, which is missing",
                             file=str(path.parent / name), prim=prim)
    return name


def _image(path: Path, manifest: dict) -> str:
    """The image the page reads (atlas.png where the bake wrote one, else atlas.exr); it must
    exist."""
    name = "atlas.png" if "atlas.png" in manifest["cloudbake"]["images"] else "atlas.exr"
    return _present(path, manifest, name, "lists")


def _sections(manifest: dict) -> list[dict]:
    section = manifest["cloudbake"]
    return section["clouds"] if is_packed(manifest) else [section]


def _sixway_images(path: Path, manifest: dict) -> tuple[str, str] | None:
    """The two six-way maps the page reads (EXR preferred), None for a bake without them;
    they must exist."""
    declared = [s.get("maps", {}).get("six-way") for s in _sections(manifest)]
    if not all(declared):
        return None
    suffix = ".exr" if f"{POSITIVE}.exr" in declared[0]["images"] else ".png"
    return tuple(_present(path, manifest, m + suffix, "declares six-way map")
                 for m in (POSITIVE, NEGATIVE))


def _depth_image(path: Path, manifest: dict, kind: str = "depth") -> str | None:
    """The depth map (or with `kind` "spread" the spread map) the page reads (EXR
    preferred), None for a bake without one; it must exist and be the atlas' size."""
    declared = [s.get("maps", {}).get(kind) for s in _sections(manifest)]
    if not all(declared):
        return None
    name = f"{kind}.exr" if f"{kind}.exr" in declared[0]["images"] else f"{kind}.png"
    return check_depth_file(path.parent / name, manifest, kind)


def _cloud_names(manifest: dict) -> tuple[str, ...]:
    return tuple(s["cloud"]["name"] for s in _sections(manifest))


def _prefixed(textures: dict[str, dict], prefix: str) -> dict[str, dict]:
    return {name: {"image": prefix + t["image"],
                   "sixway": tuple(prefix + m for m in t["sixway"]) if t["sixway"] else None}
            for name, t in textures.items()}


def read_bake_folder(folder: str | Path, texture: str = "png") -> BakeFolder:
    """The checked contents of a bake folder, with the GPU textures `texture` (view
    --texture) may load; CloudbakeError naming the file otherwise."""
    root = Path(folder)
    if not root.is_dir():
        raise CloudbakeError("not a folder", file=str(root))
    paths = _manifest_paths(root)
    if not paths:
        raise CloudbakeError(f"not a bake folder: no {MANIFEST} in it or in its sub-folders",
                             file=str(root))
    atlases = []
    for path in paths:
        manifest = _load(path)
        rel = path.parent.relative_to(root).as_posix()
        prefix = "" if rel == "." else rel + "/"
        sixway = _sixway_images(path, manifest)
        depth = _depth_image(path, manifest)
        spread = _depth_image(path, manifest, "spread") if depth else None
        textures = texture_files(path, manifest, texture, bool(sixway))
        atlases.append(Atlas(prefix + MANIFEST, prefix + _image(path, manifest),
                             _cloud_names(manifest),
                             tuple(prefix + n for n in sixway) if sixway else None,
                             prefix + depth if depth else None, prefix + spread if spread else None,
                             _prefixed(textures, prefix)))
    return BakeFolder(root, tuple(atlases), texture)


def scene_description(bake: BakeFolder, sky_size: int) -> dict:
    """/scene.json: what the page loads (URLs under /bake/) and the constants it needs."""
    return {
        "atlases": [{"manifest": f"bake/{a.manifest}", "image": f"bake/{a.image}",
                     "clouds": list(a.clouds),
                     "sixway": [f"bake/{m}" for m in a.sixway] if a.sixway else None,
                     "depth": f"bake/{a.depth}" if a.depth else None,
                     "spread": f"bake/{a.spread}" if a.spread else None,
                     "textures": _prefixed(a.textures, "bake/")}
                    for a in bake.atlases],
        "texture": bake.texture,
        "sky": {"url": "sky.rgba", "size": sky_size},
        # Frames seen from within this angle of ±Y use the fallback up (views/camera.py).
        "up_fallback_cos": math.cos(math.radians(UP_FALLBACK_DEG)),
        "fallback_up": [float(v) for v in FALLBACK_UP],
    }
