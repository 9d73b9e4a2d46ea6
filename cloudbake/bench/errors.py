"""The error measures of the speed–accuracy sweep and its Pareto front: plain numpy."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def pareto_front(times: Sequence[float | None], errors: Sequence[float | None]) -> list[int]:
    """Indices of the points no other point beats on both time and error, fastest first.

    A point is dominated when another is no slower and no less accurate and better in one;
    points with a missing or non-finite value take no part.
    """
    valid = [i for i, (t, e) in enumerate(zip(times, errors, strict=True))
             if t is not None and e is not None and np.isfinite(t) and np.isfinite(e)]
    front: list[int] = []
    best = np.inf
    for i in sorted(valid, key=lambda i: (times[i], errors[i], i)):
        if errors[i] < best:  # faster points all had larger errors
            front.append(i)
            best = errors[i]
    return front


def relative_rms(estimate: np.ndarray, reference: np.ndarray) -> float:
    """‖estimate − reference‖ / ‖reference‖ over every element (float64)."""
    ref = np.asarray(reference, dtype=np.float64)
    diff = np.asarray(estimate, dtype=np.float64) - ref
    return float(np.sqrt(np.sum(diff * diff) / np.sum(ref * ref)))


def radiance_errors(images: Sequence[np.ndarray], references: Sequence[np.ndarray]) -> dict:
    """RGB radiance against the references: relative RMS per view, the views weighing alike.

    e_v(s) = ‖s·C_v − P_v‖ / ‖P_v‖ and each error is √(mean_v e_v²), for
    - radiance_rel_rms: s = 1, the model's radiance as is;
    - radiance_rel_rms_scaled: one exposure s for all views, the least-squares minimiser
      s = Σ⟨C_v, P_v⟩/‖P_v‖² / Σ‖C_v‖²/‖P_v‖² (the Harris–Lastra model has its own radiance
      scale; what remains is how light changes across the cloud and between views);
    - radiance_rel_rms_view_scaled: an exposure per view (the picture's shape alone).
    """
    c = [np.asarray(i, np.float64)[..., :3].ravel() for i in images]
    p = [np.asarray(r, np.float64)[..., :3].ravel() for r in references]
    energy = np.array([pv @ pv for pv in p])
    cp = np.array([cv @ pv for cv, pv in zip(c, p, strict=True)])
    cc = np.array([cv @ cv for cv in c])
    scale = float(np.sum(cp / energy) / np.sum(cc / energy)) if np.any(cc) else 0.0
    per_view = np.divide(cp, cc, out=np.zeros_like(cp), where=cc > 0)

    def error(scales: np.ndarray) -> float:
        squared = [np.sum((s * cv - pv) ** 2) for s, cv, pv in zip(scales, c, p, strict=True)]
        return float(np.sqrt(np.mean(np.array(squared) / energy)))

    ones = np.ones(len(c))
    return {"radiance_rel_rms": error(ones), "radiance_rel_rms_scaled": error(scale * ones),
            "radiance_rel_rms_view_scaled": error(per_view), "exposure_scale": scale}
