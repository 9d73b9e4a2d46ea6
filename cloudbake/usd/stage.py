"""Opening a stage with every pxr failure turned into a CloudbakeError."""

from __future__ import annotations

import os
import re

from pxr import Tf, Usd, UsdGeom

from cloudbake.errors import CloudbakeError

#: pxr's error text is "Error in 'Func' at line N in file F : 'message'"; keep the message.
_TF_MESSAGE = re.compile(r" : '(.*)'\s*$")


def tf_message(error: Exception) -> str:
    """The first human part of a pxr Tf.ErrorException (without C++ file names and lines)."""
    for line in str(error).splitlines():
        match = _TF_MESSAGE.search(line)
        if match:
            return match.group(1)
    return str(error).strip() or type(error).__name__


def open_stage(path: str) -> Usd.Stage:
    """The composed stage at `path` with every payload loaded; raises CloudbakeError."""
    if not os.path.exists(path):
        raise CloudbakeError("no such file", file=path)
    if os.path.isdir(path):
        raise CloudbakeError("is a directory, not a USD file", file=path)
    try:
        stage = Usd.Stage.Open(path, Usd.Stage.LoadAll)
    except Tf.ErrorException as error:
        raise CloudbakeError(
            f"cannot be read as USD (.usda, .usdc or .usdz): {tf_message(error)}", file=path
        ) from None
    if stage is None:
        raise CloudbakeError("cannot be read as USD (.usda, .usdc or .usdz)", file=path)
    # UsdStage::GetCompositionErrors is recent (pxr 23.11+); older builds cannot report them.
    errors = getattr(stage, "GetCompositionErrors", list)()
    if errors:
        # A layer that will not open means prims are missing: baking the rest would mislead.
        raise CloudbakeError(
            f"the stage does not compose: {errors[0]} (fix or remove the layer it names)",
            file=path,
        )
    return stage


def stage_axes(stage: Usd.Stage, path: str) -> tuple[str, float, list[str]]:
    """(upAxis, metersPerUnit, notes) of the stage, with USD's fallbacks when unauthored."""
    notes = []
    up_axis = str(UsdGeom.GetStageUpAxis(stage))
    if not stage.HasAuthoredMetadata("upAxis"):
        notes.append("upAxis not authored: Y assumed (USD's fallback)")
    if up_axis not in ("Y", "Z"):
        raise CloudbakeError(f"upAxis {up_axis!r} is not supported (Y or Z)", file=path)
    meters_per_unit = float(UsdGeom.GetStageMetersPerUnit(stage))
    if not stage.HasAuthoredMetadata("metersPerUnit"):
        notes.append(
            f"metersPerUnit not authored: {meters_per_unit:g} assumed (USD's fallback, centimetres)"
        )
    if not (meters_per_unit > 0.0 and meters_per_unit < float("inf")):
        raise CloudbakeError(f"metersPerUnit {meters_per_unit} must be > 0", file=path)
    return up_axis, meters_per_unit, notes
