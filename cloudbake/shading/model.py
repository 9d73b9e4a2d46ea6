"""Model parameters and their SkyWorks defaults (spec/shading.md, "Constants")."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

PHASES = ("rayleigh", "isotropic", "henyey-greenstein")


@dataclass(frozen=True)
class ModelParams:
    extinction: float = 80.0  #: τ
    albedo: float = 0.9  #: a (per-particle albedo overrides it)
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
