"""One convergence check for the tests (in the spirit of Mitsuba's ChiSquareTest class).

A method refined step by step (more frames, a finer light buffer, more slices, more samples)
must get closer to its reference at every step and end close enough. On failure the check
names the step that broke it and writes the images it was given, so that the failure can be
looked at rather than guessed at.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class ConvergenceCheck:
    """Errors by refinement step (in refining order) must fall, strictly, at every step.

    bound: the last error must be under it; ratio: the last error under ratio × the first;
    ceiling: every error at most it (e.g. 1 for a transmittance).
    """

    name: str
    bound: float | None = None
    ratio: float | None = None
    ceiling: float | None = None

    def check(self, errors: Mapping[object, float],
              images: Mapping[str, np.ndarray] | None = None) -> None:
        steps, values = list(errors), [float(v) for v in errors.values()]
        problems = [f"{b!r} ({vb:.4g}) is not below {a!r} ({va:.4g})"
                    for a, b, va, vb in zip(steps, steps[1:], values, values[1:], strict=False)
                    if not vb < va]
        if self.bound is not None and not values[-1] < self.bound:
            problems.append(f"the last error {values[-1]:.4g} is not under {self.bound:.4g}")
        if self.ratio is not None and not values[-1] < self.ratio * values[0]:
            problems.append(f"the last error is not under {self.ratio} × the first")
        if self.ceiling is not None and max(values) > self.ceiling:
            problems.append(f"an error is over {self.ceiling:.4g}")
        if problems:
            where = self._write(images or {})
            table = ", ".join(f"{s!r}: {v:.4g}" for s, v in zip(steps, values, strict=True))
            raise AssertionError(f"{self.name} does not converge: {'; '.join(problems)} "
                                 f"(errors {table}){where}")

    def _write(self, images: Mapping[str, np.ndarray]) -> str:
        if not images:
            return ""
        root = Path(os.environ.get("CLOUDBAKE_TEST_ARTIFACTS", tempfile.gettempdir()))
        folder = root / "cloudbake-convergence" / self.name.replace(" ", "_")
        folder.mkdir(parents=True, exist_ok=True)
        for label, image in images.items():
            np.save(folder / f"{label}.npy", np.asarray(image))
        return f"; images written to {folder}"
