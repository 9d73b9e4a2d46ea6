"""The texture formats a bake can write (`--texture`), and what each costs on the GPU.

Bytes on the GPU follow the formats' block sizes (every block here is 16 bytes): BC7 and
UASTC (transcoded to BC7 or ASTC 4×4) 1 B/texel, ASTC 6×6 16/36 B/texel, the RGBA8 PNG
4 B/texel and the half-float EXR 8 B/texel; a level of w × h texels takes
ceil(w/bw) · ceil(h/bh) blocks (docs/spec impostors.md, "Engine textures").
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass, replace

from cloudbake.errors import CloudbakeError


@dataclass(frozen=True)
class TextureFormat:
    """One `--texture` choice: its container, block and the ids the containers store."""

    name: str
    container: str  #: "dds" or "ktx2"
    codec: str  #: "bc7", "astc" or "uastc"
    block: tuple[int, int]  #: texels across and down one 16-byte block
    vk_srgb: int  #: VkFormat of the sRGB colour atlas (0: VK_FORMAT_UNDEFINED, UASTC)
    vk_linear: int  #: VkFormat of linear maps
    dxgi_srgb: int = 0  #: DXGI_FORMAT (DDS only)
    dxgi_linear: int = 0
    package: str = ""  #: the PyPI package of its encoder
    module: str = ""  #: the module that package installs
    block_bytes: int = 16  #: bytes of one block

    @property
    def suffix(self) -> str:
        return f".{self.container}"


#: Vulkan's VkFormat (KTX 2.0 §3.1) and DXGI_FORMAT values (Microsoft DXGI_FORMAT enumeration).
FORMATS: dict[str, TextureFormat] = {f.name: f for f in (
    TextureFormat("dds-bc7", "dds", "bc7", (4, 4), 146, 145, dxgi_srgb=99, dxgi_linear=98,
                  package="etcpak", module="etcpak"),
    TextureFormat("ktx2-bc7", "ktx2", "bc7", (4, 4), 146, 145,
                  package="etcpak", module="etcpak"),
    TextureFormat("ktx2-astc", "ktx2", "astc", (6, 6), 166, 165,
                  package="astc-encoder-py", module="astc_encoder"),
    TextureFormat("ktx2-uastc", "ktx2", "uastc", (4, 4), 0, 0,
                  package="alktx2", module="alktx2"),
)}
TEXTURE_NAMES = tuple(FORMATS)
#: One-channel data (a depth map) in the containers of the --texture names that have a block
#: format for it: BC4 UNORM (8-byte 4×4 blocks, one channel), what engines keep such maps in.
ONE_CHANNEL: dict[str, TextureFormat] = {name: TextureFormat(
    name, FORMATS[name].container, "bc4", (4, 4), 139, 139, dxgi_srgb=80, dxgi_linear=80,
    package="etcpak", module="etcpak", block_bytes=8) for name in ("dds-bc7", "ktx2-bc7")}
BLOCK_BYTES = 16
#: The ASTC footprints --vram-budget may choose for ktx2-astc (texels across × down a block,
#: finest first), with their VkFormats (sRGB, UNORM; KTX 2.0 §3.1 / Vulkan's VkFormat):
#: 8, 5.12, 3.56 and 2 bits a texel. Without a budget ktx2-astc is 6×6.
ASTC_FOOTPRINTS: dict[tuple[int, int], tuple[int, int]] = {
    (4, 4): (158, 157), (5, 5): (162, 161), (6, 6): (166, 165), (8, 8): (172, 171)}
#: GPU bytes per texel of the uncompressed outputs (README, "Outputs"): what an engine uploads.
PLAIN_TEXEL_BYTES = {"png": 4, "exr": 8}


def astc_format(block: tuple[int, int]) -> TextureFormat:
    """ktx2-astc at another footprint (one of ASTC_FOOTPRINTS): the same name and file."""
    srgb, linear = ASTC_FOOTPRINTS[tuple(block)]
    return replace(FORMATS["ktx2-astc"], block=tuple(block), vk_srgb=srgb, vk_linear=linear)


def astc_label(block: tuple[int, int]) -> str:
    """The manifest's and the report's name of an ASTC footprint: ASTC_6x6."""
    return f"ASTC_{block[0]}x{block[1]}"


def block_label(fmt: TextureFormat) -> str:
    """The manifest's name of `fmt`'s block: BC7, ASTC_6x6, UASTC_4x4, BC4_UNORM."""
    if fmt.codec == "astc":
        return astc_label(fmt.block)
    if fmt.codec == "uastc":
        return f"UASTC_{fmt.block[0]}x{fmt.block[1]}"
    return "BC4_UNORM" if fmt.codec == "bc4" else fmt.codec.upper()


def parse_block(label: str) -> tuple[int, int]:
    """(w, h) of an ASTC_WxH label (astc_label's)."""
    w, h = label.split("_", 1)[1].split("x")
    return int(w), int(h)


def texture_file(stem: str, fmt: TextureFormat) -> str:
    """`stem`.dds, `stem`.ktx2 (BC7), `stem`.astc.ktx2 or `stem`.uastc.ktx2."""
    if fmt.codec in ("astc", "uastc"):
        return f"{stem}.{fmt.codec}.ktx2"
    return f"{stem}{fmt.suffix}"


def texture_format(name: str) -> TextureFormat:
    if name not in FORMATS:
        raise CloudbakeError(f"unknown texture format {name!r}; known: {', '.join(FORMATS)}")
    return FORMATS[name]


def require_encoder(fmt: TextureFormat) -> None:
    """One line naming the package to install when `fmt`'s encoder is missing."""
    missing = [m for m in (fmt.module, "zstandard" if fmt.codec == "uastc" else "")
               if m and importlib.util.find_spec(m) is None]
    if missing:
        package = fmt.package if fmt.module in missing else "zstandard"
        raise CloudbakeError(f"--texture {fmt.name} needs the {package} package: pip install "
                             f"{package} (or pip install 'cloudbake[textures]')")


def level_sizes(width: int, height: int) -> list[tuple[int, int]]:
    """The full mip chain's sizes, level 0 down to 1 × 1 (each side floor-halved, at least 1)."""
    sizes = [(width, height)]
    while sizes[-1] != (1, 1):
        w, h = sizes[-1]
        sizes.append((max(1, w // 2), max(1, h // 2)))
    return sizes


def level_bytes(width: int, height: int, block: tuple[int, int],
                block_bytes: int = BLOCK_BYTES) -> int:
    bw, bh = block
    return -(-width // bw) * -(-height // bh) * block_bytes


def texture_bytes(fmt: TextureFormat, width: int, height: int) -> int:
    """Video memory of one width × height texture of `fmt`, full mip chain."""
    return sum(level_bytes(w, h, fmt.block, fmt.block_bytes) for w, h in level_sizes(width, height))


#: GPU bytes per texel of the one-channel depth map in the plain outputs: depth.png is 16-bit
#: (R16), depth.exr half (R16F).
DEPTH_TEXEL_BYTES = {"png": 2, "exr": 2}


def depth_gpu_bytes(name: str, width: int, height: int) -> int:
    """Video memory of a width × height depth map as format `name` holds it, full mip chain:
    R16 / R16F for png / exr, BC4 in the BC7 formats' containers, none in ASTC or UASTC
    (which hold no one-channel block: their depth map stays depth.exr/png)."""
    if name in DEPTH_TEXEL_BYTES:
        return sum(w * h * DEPTH_TEXEL_BYTES[name] for w, h in level_sizes(width, height))
    return texture_bytes(ONE_CHANNEL[name], width, height) if name in ONE_CHANNEL else 0


def gpu_bytes(name: str, width: int, height: int, mips: bool = True,
              block: tuple[int, int] | None = None) -> int:
    """Video memory of one width × height texture in format `name` (a `--texture` name, or
    png / exr), with its full mip chain unless `mips` is False; `block` another footprint
    than the format's own (ktx2-astc under --vram-budget)."""
    sizes = level_sizes(width, height) if mips else [(width, height)]
    if name in PLAIN_TEXEL_BYTES:
        return sum(w * h * PLAIN_TEXEL_BYTES[name] for w, h in sizes)
    block = block or texture_format(name).block
    return sum(level_bytes(w, h, block) for w, h in sizes)
