"""Model parameters and their SkyWorks defaults (README, "Model options")."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from cloudbake.scene import DEFAULT_ALBEDO

PHASES = ("rayleigh", "isotropic", "henyey-greenstein")

#: `--model NAME`: the parameters each model sets, under whatever the user sets explicitly.
#: "harris" is the paper's model with SkyWorks's constants, unchanged (the defaults below).
#: "calibrated" is the same model and light pass with three constants fitted to the Mitsuba
#: path-traced references of benchmarks/render_references.py (HG g = 0.85, albedo 0.9, the
#: default sun, no sky) by benchmarks/calibrate.py: each of the four views' relative RMS
#: radiance error weighs alike; 0.37 against the paper's constants' 66 (they are 50–130× too
#: bright beside and in front of the sun, 3× too dark against it). A forward-peaked phase and a
#: small scatter factor; the tiny ambient is the multiple-scattering fill (the references have
#: no sky light).
MODELS: dict[str, dict] = {
    "harris": {},
    "calibrated": {"phase": "henyey-greenstein", "g": 0.8, "albedo": 0.09, "ambient": 0.007},
}


@dataclass(frozen=True)
class ModelParams:
    extinction: float = 80.0  #: τ
    albedo: float = DEFAULT_ALBEDO  #: a (per-particle albedo overrides it)
    solid_angle: float = 0.09  #: γ, steradians: the forward-scattering cone
    splat_peak: float = 0.4  #: v0, the splat texture's value at its centre
    ambient: float = 0.3
    phase: str = "rayleigh"  #: one of PHASES
    g: float = 0.0  #: Henyey–Greenstein asymmetry
    attenuation: bool = True  #: False: every particle sees the full light (no self-shadowing)
    light_buffer: int = 256  #: L, the light buffer is L × L texels
    model: str = "harris"

    @property
    def scatter(self) -> float:
        """a·τ·γ/(4π): the scatter factor (≈ 0.516 with the defaults)."""
        return self.albedo * self.extinction * self.solid_angle / (4.0 * math.pi)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def named(cls, model: str = "harris", **overrides) -> ModelParams:
        """The parameters of `model` (one of MODELS) with `overrides` on top."""
        return cls(**{**MODELS[model], **overrides, "model": model})
