"""Block-compressed GPU textures: mip chains per tile, BC7 / ASTC / UASTC encoders, and the
DDS and KTX 2.0 containers (README, "Engine textures"). Plain images in, files out: this
package knows tiles and texels, nothing of clouds.
"""
