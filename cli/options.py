"""The options the commands share, their parsers and their ranges.

Ranges come from schemas/config.schema.json, so a value the config file refuses is refused on
the command line too, there in click's words with exit code 2. Defaults are shown in one
style, `[default: …]`, by every command.
"""

from __future__ import annotations

import click

from cloudbake import api
from cloudbake.config import BakeOptions, OptionError
from cloudbake.errors import CloudbakeError
from cloudbake.schemas import load_schema
from cloudbake.shading.model import MODELS, PHASES, ModelParams
from cloudbake.views.layouts import CONVENTIONS, LAYOUTS


class Option(click.Option):
    """A click option whose described default (`show_default="8 bounding radii"`) reads
    `[default: 8 bounding radii]`, like a plain one, not click's `[default: (…)]`."""

    def get_help_extra(self, ctx):
        extra = super().get_help_extra(ctx)
        if isinstance(self.show_default, str) and "default" in extra:
            extra["default"] = self.show_default
        return extra


def option(*names, **attrs):
    """click.option with the one default style of every cloudbake command."""
    return click.option(*names, cls=Option, **attrs)


def schema_range(section: str, key: str) -> click.IntRange | click.FloatRange:
    """The click range type of a numeric config key (the number branch of a oneOf)."""
    spec = load_schema("config")["properties"][section]["properties"][key]
    if "oneOf" in spec:
        spec = next(s for s in spec["oneOf"] if s.get("type") in ("integer", "number"))
    if spec.get("type") == "array":
        spec = spec["items"]
    kind = click.IntRange if spec["type"] == "integer" else click.FloatRange
    return kind(min=spec.get("minimum", spec.get("exclusiveMinimum")),
                max=spec.get("maximum", spec.get("exclusiveMaximum")),
                min_open="exclusiveMinimum" in spec, max_open="exclusiveMaximum" in spec)


def _auto_or(section: str, key: str):
    """A callback: 'auto', or a value in the config schema's range for section.key."""
    def parse(ctx, param, value):
        if value is None or value == "auto":
            return value
        kind = schema_range(section, key)
        return kind.convert(value, param, ctx)
    return parse


def _frames(ctx, param, value):
    if value is None or value == "auto":
        return value
    kind = schema_range("bake", "frames")
    if "x" in value.lower():
        parts = value.lower().split("x")
        if len(parts) != 2:
            raise click.BadParameter(f"{value!r}: expected N, COLSxROWS or auto", ctx, param)
        return [kind.convert(v, param, ctx) for v in parts]
    try:
        return kind.convert(value, param, ctx)
    except click.BadParameter:
        if not value.strip().lstrip("-").isdigit():
            raise click.BadParameter(f"{value!r}: expected N, COLSxROWS or auto", ctx,
                                     param) from None
        raise


def _formats(ctx, param, value):
    if value is None:
        return None
    formats = [v.strip() for v in value.split(",") if v.strip()]
    bad = [f for f in formats if f not in ("png", "exr")]
    if bad or not formats or len(set(formats)) != len(formats):
        raise click.BadParameter(f"{value!r}: expected png, exr or png,exr", ctx, param)
    return formats


def _maps(ctx, param, value):
    if value is None:
        return None
    if value.strip() == "none":
        return []
    maps = [v.strip() for v in value.split(",") if v.strip()]
    if (not maps or any(m not in ("six-way", "depth", "spread") for m in maps)
            or len(set(maps)) != len(maps)):
        raise click.BadParameter(f"{value!r}: expected a list of six-way, depth, spread (e.g. "
                                 "six-way,depth or depth,spread) or none", ctx, param)
    return maps


def prim_paths(ctx, param, value):
    bad = [v for v in value if not v.startswith("/")]
    if bad:
        raise click.BadParameter(f"{bad[0]!r}: a prim path is absolute, e.g. /World/cumulus",
                                 ctx, param)
    return value


def output_path(ctx, param, value):
    if value is not None and not value.strip():
        raise click.BadParameter("an empty path; name the output", ctx, param)
    return value


def layer_path(ctx, param, value):
    """-o of shade and generate: a path USD can write (it picks the format by the suffix)."""
    from cloudbake.usd.write import LAYER_SUFFIXES  # here: USD loads only when it is needed

    output_path(ctx, param, value)
    if value is not None and not value.lower().endswith(LAYER_SUFFIXES):
        raise click.BadParameter(
            f"{value!r}: a USD layer ends in {', '.join(LAYER_SUFFIXES)} (USD picks the "
            "format by it; .usdz packages are not written)", ctx, param)
    return value


def _apply(func, options):
    for option in reversed(options):
        func = option(func)
    return func


def input_options(func):
    """What to read: `bake`, `shade` and `inspect`."""
    return _apply(func, [
        option("--config", "config_path", type=click.Path(dir_okay=False),
                     help="A bake.toml: every option can live there; the command line wins."),
        option("--prim", "prims", multiple=True, metavar="PATH", callback=prim_paths,
                     help="Only the clouds under this prim path (repeatable).  "
                     "[default: all clouds]"),
        option("--time", "time_code", type=float, metavar="CODE",
                     help="Time code to read.  [default: the stage's default time]"),
        option("--default-radius", type=schema_range("bake", "default_radius"),
                     metavar="M", show_default=str(BakeOptions.default_radius),
                     help="Particle radius in metres where a prim has no widths."),
    ])


def planning_options(func):
    """What a bake renders for each cloud: `bake` and `inspect` plan alike."""
    return _apply(func, [
        option("--texture", "textures", multiple=True, type=click.Choice(api.TEXTURE_NAMES),
                     help="GPU texture beside the atlas (repeatable): dds-bc7, ktx2-bc7, "
                     "ktx2-astc (6×6), ktx2-uastc (README, Engine textures)."),
        option("--maps", callback=_maps, metavar="LIST", show_default=",".join(BakeOptions.maps),
                     help="Maps beside the colour atlas: six-way (README, Relightable frames), "
                     "depth (README, Depth maps), or none; the maps count in the video memory."),
        option("--vram-budget", type=click.FloatRange(min=0, min_open=True), metavar="MIB",
                     help="Video memory all clouds' textures may take: tiles are halved "
                     "(largest zoom error kept smallest) until they fit."),
        option("--layout", type=click.Choice(LAYOUTS), show_default=BakeOptions.layout,
                     help="Frame layout (explicit: the directions in the config)."),
        option("--convention", type=click.Choice(CONVENTIONS),
                     show_default=BakeOptions.convention,
                     help="Axis convention of the octahedral maps (see README)."),
        option("--frames", callback=_frames, metavar="N|COLSxROWS|auto",
                     show_default="auto",
                     help="N×N frames, COLSxROWS (latlong), or the smallest grid within "
                     "--angle-tolerance."),
        option("--tile", callback=_auto_or("bake", "tile"), metavar="PX|auto",
                     show_default="auto",
                     help="Tile size in pixels (a power of two), or Harris's zoom rule."),
        option("--angle-tolerance", type=schema_range("bake", "angle_tolerance"),
                     metavar="DEG", show_default=str(BakeOptions.angle_tolerance),
                     help="Largest angle from any view to its nearest frame (--frames auto)."),
        option("--max-atlas", type=schema_range("bake", "max_atlas"), metavar="PX",
                     show_default=str(BakeOptions.max_atlas), help="Atlas size limit."),
        option("--supersample", type=schema_range("bake", "supersample"), metavar="K",
                     show_default=str(BakeOptions.supersample),
                     help="Render at K× and box-filter down."),
        option("--near-distance", type=schema_range("view", "near_distance"),
                     metavar="M", show_default="8 bounding radii",
                     help="Nearest viewing distance (sizes tiles with --tile auto)."),
        option("--screen-height", type=schema_range("view", "screen_height"),
                     metavar="PX", show_default="1080",
                     help="Screen height (sizes tiles with --tile auto)."),
        option("--fov", type=schema_range("view", "fov"), metavar="DEG",
                     show_default="60", help="Vertical field of view (sizes tiles with "
                     "--tile auto)."),
        option("--pack", is_flag=True,
                     help="All clouds' frames in one atlas and one manifest."),
    ])


def model_options(func):
    """The light pass and the shading model: `bake` and `shade`."""
    defaults = ModelParams()
    return _apply(func, [
        option("--method", type=click.Choice(["exact", "readback", "slices"]),
                     show_default=BakeOptions.method, help="Light-pass method."),
        option("--model", "model_name", type=click.Choice(["harris", "calibrated", "octaves"]),
                     show_default=defaults.model,
                     help="harris: the paper; calibrated: fitted to the path tracer; octaves: "
                          "multiple scattering by octaves, fitted to it."),
        option("--octaves", type=schema_range("model", "octaves"), metavar="K",
                     show_default=f"{MODELS['octaves']['octaves']} (the fit's)",
                     help="Octaves of --model octaves."),
        option("--phase", type=click.Choice(PHASES), show_default=defaults.phase,
                     help="Phase function of the eye pass."),
        option("--g", "hg_g", type=schema_range("model", "g"),
                     show_default=f"{defaults.g} (0.8 with --model calibrated)",
                     help="Henyey–Greenstein asymmetry (needs --phase henyey-greenstein)."),
        option("--attenuation/--no-attenuation", default=None,
                     show_default="--attenuation", help="Self-shadowing in the light pass."),
        option("--light-buffer", type=schema_range("model", "light_buffer"),
                     metavar="PX", show_default=str(defaults.light_buffer),
                     help="Light-buffer size L (L×L texels)."),
        option("--skip-invalid", is_flag=True,
                     help="Bake the valid clouds; report the invalid ones as skipped."),
    ])


def overwrite_option(func):
    """--overwrite: every command that writes a file or folder."""
    return option("--overwrite", is_flag=True,
                  help="Replace an output cloudbake wrote before (never other files).")(func)


def output_folder(func):
    """-o/--output of the commands that write a folder (bake, fly, bake-many)."""
    return option("-o", "--output", "out", required=True, type=click.Path(file_okay=False),
                  callback=output_path,
                  help="Output folder (appears whole or not at all).")(func)


def parse_size(ctx, param, value: str | None) -> tuple[int, int] | None:
    """WxH in pixels, both positive (`fly` and `view --screenshot`)."""
    if value is None:
        return None
    try:
        width, height = (int(v) for v in value.lower().split("x"))
    except ValueError:
        raise click.BadParameter(f"{value!r}: expected WxH, e.g. 1280x720", ctx,
                                 param) from None
    if width < 1 or height < 1:
        raise click.BadParameter(f"{value!r}: width and height must be positive", ctx, param)
    return width, height


def size_option(help: str):
    """--size WxH, 1280x720 unless given."""
    return option("--size", callback=parse_size, default="1280x720", show_default=True,
                  metavar="WxH", help=help)


def bake_output_options(func):
    """What `bake` writes."""
    return _apply(func, [
        option("--format", "formats", callback=_formats, metavar="LIST",
                     show_default="png,exr", help="Atlas image formats."),
        option("--alpha", type=click.Choice(["straight", "premultiplied"]),
                     show_default=BakeOptions.alpha,
                     help="Alpha of atlas.png (the EXR is always premultiplied)."),
        option("--exposure", callback=_auto_or("bake", "exposure"), metavar="auto|X",
                     show_default="auto",
                     help="Factor on atlas.png, preview.png and glTF colours (never the EXR); "
                     "auto: at most 1% of opaque texels clip."),
        option("--maps-method", type=click.Choice(["fast", "exact"]),
                     show_default=BakeOptions.maps_method,
                     help="Six-way lights: interpolated light passes (fast) or six per frame."),
        option("--timings", is_flag=True,
                     help="Record wall-clock timings in report.json (then it differs run to "
                     "run)."),
    ])


def overrides(kw: dict) -> dict:
    """The command line as a config document ({section: {key: value}}; None: not given)."""
    return {
        "bake": {
            "prims": list(kw.get("prims") or []) or None,
            "time": kw.get("time_code"),
            "method": kw.get("method"),
            "default_radius": kw.get("default_radius"),
            "layout": kw.get("layout"),
            "convention": kw.get("convention"),
            "frames": kw.get("frames"),
            "tile": kw.get("tile"),
            "angle_tolerance": kw.get("angle_tolerance"),
            "max_atlas": kw.get("max_atlas"),
            "supersample": kw.get("supersample"),
            "format": kw.get("formats"),
            "alpha": kw.get("alpha"),
            "exposure": kw.get("exposure"),
            "pack": True if kw.get("pack") else None,
            "maps": kw.get("maps"),
            "maps_method": kw.get("maps_method"),
            "texture": list(kw.get("textures") or []) or None,
            "vram_budget": kw.get("vram_budget"),
            "skip_invalid": True if kw.get("skip_invalid") else None,
        },
        "view": {
            "near_distance": kw.get("near_distance"),
            "screen_height": kw.get("screen_height"),
            "fov": kw.get("fov"),
        },
        "model": {
            "model": kw.get("model_name"),
            "phase": kw.get("phase"),
            "g": kw.get("hg_g"),
            "attenuation": kw.get("attenuation"),
            "light_buffer": kw.get("light_buffer"),
            "octaves": kw.get("octaves"),
        },
    }


def option_name(key: str) -> str:
    """The command-line option of a config key (section.key)."""
    name = key.split(".")[-1]
    return {"model": "--model", "format": "--format", "prims": "--prim",
            "time": "--time"}.get(name, "--" + name.replace("_", "-"))


def bake_options(config_path: str | None, kw: dict) -> BakeOptions:
    """The bake options of a command line (and its --config); a contradiction among options
    given here is a usage error, one in the config file is bad input."""
    given = overrides(kw)
    try:
        return api.options_from(config_path, given)
    except OptionError as exc:
        section, key = exc.key.split(".")
        if given.get(section, {}).get(key) is not None:
            raise click.BadParameter(exc.message,
                                     param_hint=f"'{option_name(exc.key)}'") from None
        raise CloudbakeError(f"{exc.key}: {exc.message}", file=config_path) from None
    except CloudbakeError as exc:
        if exc.file != "options":  # the config file's own errors: bad input, exit 1
            raise
        # What the config file allows but this command line broke (the file was checked
        # alone first): a usage error, named by its option.
        where, _, why = exc.message.partition(": ")
        key = ".".join(where.split(".")[:2])
        raise click.BadParameter(why, param_hint=f"'{option_name(key)}'") from None
