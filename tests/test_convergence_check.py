"""The tests' convergence check itself: it passes falling errors and fails the others."""

from __future__ import annotations

import numpy as np
import pytest

from tests.convergence import ConvergenceCheck


def test_falling_errors_under_their_bounds_pass():
    ConvergenceCheck("ok", bound=0.2, ratio=0.5, ceiling=1.0).check({1: 0.9, 2: 0.4, 4: 0.1})


@pytest.mark.parametrize(("errors", "check", "says"), [
    ({1: 0.5, 2: 0.5}, ConvergenceCheck("flat"), "2 (0.5) is not below 1 (0.5)"),
    ({1: 0.5, 2: 0.3}, ConvergenceCheck("loose", bound=0.1), "not under 0.1"),
    ({1: 0.5, 2: 0.3}, ConvergenceCheck("slow", ratio=0.5), "0.5 × the first"),
    ({1: 1.5, 2: 0.3}, ConvergenceCheck("over", ceiling=1.0), "over 1"),
])
def test_each_way_of_not_converging_fails_saying_which(errors, check, says):
    with pytest.raises(AssertionError, match=None) as caught:
        check.check(errors)
    assert says in str(caught.value) and check.name in str(caught.value)


def test_a_failure_writes_the_images_it_was_given(tmp_path, monkeypatch):
    monkeypatch.setenv("CLOUDBAKE_TEST_ARTIFACTS", str(tmp_path))
    image = np.arange(12.0).reshape(1, 3, 4)
    with pytest.raises(AssertionError, match="images written to"):
        ConvergenceCheck("with images").check({1: 0.1, 2: 0.2}, {"k2": image})
    written = tmp_path / "cloudbake-convergence" / "with_images" / "k2.npy"
    assert np.array_equal(np.load(written), image)
