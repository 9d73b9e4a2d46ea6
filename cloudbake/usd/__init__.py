"""USD in and out: stages → baked-space Scenes, and per-particle colours → USD layers."""

from cloudbake.usd.describe import describe
from cloudbake.usd.read import StageScene, read_stage
from cloudbake.usd.write import write_points_stage, write_shade_layer

__all__ = ["StageScene", "describe", "read_stage", "write_points_stage", "write_shade_layer"]
