"""The named tolerances hold the margins their comments claim over the quantities they bound
(ulps and rounding steps computed here with numpy)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cloudbake.tolerances import LIGHT_PASS_RTOL, TOL, Tolerances


def test_every_tolerance_is_a_positive_finite_number_and_tol_is_frozen():
    for field in dataclasses.fields(Tolerances):
        value = getattr(TOL, field.name)
        assert isinstance(value, float) and math.isfinite(value) and value > 0, field.name
    with pytest.raises(dataclasses.FrozenInstanceError):
        TOL.float64 = 1.0
    assert TOL.light_pass_rtol == LIGHT_PASS_RTOL


def test_storage_and_far_tolerances_cover_the_ulps_they_name():
    assert TOL.float32_storage >= np.spacing(np.float32(1.0)) / 1.0  # one float32 ulp at 1
    assert TOL.float64_far >= np.spacing(1e5)  # float64 coordinates ~1e5 from the origin
    assert TOL.float64 >= 1000 * np.spacing(1.0)  # "a few thousand ulps of 2⁻⁵²"


def test_the_rounding_steps_of_the_image_formats_fit_inside_their_tolerances():
    assert TOL.half_float >= 2.0**-11  # half a float16 step at 1 (11 significant bits)
    assert TOL.png16_code >= 65535 * float(np.finfo(np.float32).eps) / 2  # half a float32 ulp
    assert TOL.impostor_8bit_rms == pytest.approx(2 / 255)  # two 8-bit roundings
