"""Bakes the bundled cumulus once per model option and lays the results side by side.

    python examples/model_previews.py            # writes out/models/<option>/ and the picture
    python examples/model_previews.py --picture docs/images/model-options.png

One row per config in examples/models/ (the paper's model, without light attenuation, isotropic
scattering, a forward-peaked phase), three columns: the sun behind the viewer, the viewer
looking towards the sun from beside the cloud, and a side view. Each bake is an ordinary
`cloudbake bake` with the option's config; the frames are an 8 × 8 octahedral grid of 128 px
cells here so that the against-the-sun view (below the horizon for a high sun) is covered and
the four bakes take seconds.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from cloudbake import api
from cloudbake.atlas.images import read_image, srgb_encode, write_rgba8
from cloudbake.atlas.preview import view_over_sky

HERE = Path(__file__).resolve().parent
OPTIONS = ("harris", "no_attenuation", "isotropic", "forward_peaked")
FAST = {"bake": {"layout": "octahedral", "frames": 8, "tile": 128, "format": ["exr"]}}
SIZE, GAP = 160, 6


def views(sun: np.ndarray) -> list[np.ndarray]:
    """Directions (cloud → viewer): sun behind the viewer, towards the sun, from the side."""
    side = np.cross(sun, [0.0, 1.0, 0.0])
    towards = sun + [0.0, 0.5, 0.0]  # against the sun, raised a little off the light's axis
    return [v / np.linalg.norm(v) for v in (-sun, towards, side)]


def bake_option(name: str, out: Path) -> tuple[np.ndarray, dict, np.ndarray]:
    options = api.options_from(str(HERE / "models" / f"{name}.toml"), FAST)
    report = api.bake(str(HERE / "cumulus.usda"), str(out / name), options, overwrite=True)
    cloud = out / name / report["clouds"][0]["name"]
    manifest = json.loads((cloud / "atlas.json").read_text(encoding="utf-8"))
    sun = np.asarray(report["lights"][0]["direction"], dtype=np.float64)
    return read_image(cloud / "atlas.exr"), manifest, sun


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/models", help="where the bakes go")
    parser.add_argument("--picture", default="out/models/model-options.png")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in OPTIONS:
        atlas, manifest, sun = bake_option(name, out)
        rows.append([view_over_sky(atlas, manifest, d, SIZE) for d in views(sun)])
    width = GAP + 3 * (SIZE + GAP)
    canvas = np.full((GAP + len(rows) * (SIZE + GAP), width, 3), 0.05)
    for r, row in enumerate(rows):
        for c, view in enumerate(row):
            y, x = GAP + r * (SIZE + GAP), GAP + c * (SIZE + GAP)
            canvas[y : y + SIZE, x : x + SIZE] = view
    encoded = np.rint(srgb_encode(canvas) * 255.0).astype(np.uint8)
    opaque = np.full((*encoded.shape[:2], 1), 255, dtype=np.uint8)
    Path(args.picture).parent.mkdir(parents=True, exist_ok=True)
    write_rgba8(args.picture, np.concatenate([encoded, opaque], axis=-1))
    print(f"wrote {args.picture}: rows {', '.join(OPTIONS)}; columns sun behind the viewer, "
          "towards the sun, side")


if __name__ == "__main__":
    main()
