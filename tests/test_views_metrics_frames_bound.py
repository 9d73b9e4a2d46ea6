"""`--frames auto` passes over grids by a lower bound of their coverage; the choice must be
the one measuring every grid in full would make."""

from __future__ import annotations

import math

import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.views.layouts import make_layout
from cloudbake.views.metrics import _angular_coverage, _coverage_lower_bound, choose_frames

SAMPLES = 4000  # fewer than the default: the same rule, a quicker test


def _brute_force(name: str, tolerance: float, max_frames: int = 64):
    """((cols, rows), coverage) of the first grid within the tolerance, or (None, coverage of
    the largest grid) when none is."""
    for n in range(2, max_frames + 1):
        layout = make_layout(name, n)
        if max(layout.cols, layout.rows) > max_frames:
            break
        achieved = _angular_coverage(layout, SAMPLES)
        if achieved <= tolerance:
            return (layout.cols, layout.rows), achieved
    return None, achieved


@pytest.mark.parametrize("name", ["hemi-octahedral", "octahedral", "latlong"])
def test_lower_bound_never_exceeds_the_coverage(name):
    for n in (2, 3, 5, 8, 13):
        layout = make_layout(name, n)
        assert _coverage_lower_bound(layout, SAMPLES) <= _angular_coverage(layout, SAMPLES)


@pytest.mark.slow  # heavy: every grid up to 64 frames measured in full, per tolerance
@pytest.mark.parametrize("name", ["hemi-octahedral", "octahedral", "latlong"])
def test_choice_equals_measuring_every_grid(name):
    exact_9 = _angular_coverage(make_layout(name, 9), SAMPLES)
    for tolerance in (30.0, 12.0, 9.5, exact_9, math.nextafter(exact_9, 0.0), 4.0):
        grid, achieved = _brute_force(name, tolerance)
        if grid is None:  # latlong cannot reach 4° within 64 frames an axis
            with pytest.raises(CloudbakeError, match=f"reaches {achieved:.3f}°"):
                choose_frames(name, tolerance, samples=SAMPLES)
            continue
        layout, chosen = choose_frames(name, tolerance, samples=SAMPLES)
        assert ((layout.cols, layout.rows), chosen) == (grid, achieved)
