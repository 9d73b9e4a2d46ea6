"""Files for engines: particles.glb."""

from cloudbake.export.gltf import write_glb

__all__ = ["write_glb"]
