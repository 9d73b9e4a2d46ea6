"""Golden checks: a bake (or one image) against a reference, with the OIIO testsuite policy."""

from cloudbake.compare.bakes import (
    BakeVerdict,
    CloudVerdict,
    compare_bakes,
    compare_paths,
)
from cloudbake.compare.images import (
    DIFF_GAIN,
    ImageVerdict,
    Thresholds,
    compare_images,
    write_diff,
)
from cloudbake.compare.manifest import MANIFEST_VECTOR_ATOL, manifest_difference
from cloudbake.compare.report import format_table, verdict_to_dict

__all__ = [
    "DIFF_GAIN",
    "MANIFEST_VECTOR_ATOL",
    "BakeVerdict",
    "CloudVerdict",
    "ImageVerdict",
    "Thresholds",
    "compare_bakes",
    "compare_images",
    "compare_paths",
    "format_table",
    "manifest_difference",
    "verdict_to_dict",
    "write_diff",
]
