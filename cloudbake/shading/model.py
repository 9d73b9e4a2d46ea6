"""Model parameters and their SkyWorks defaults (README, "Model options")."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from cloudbake.errors import CloudbakeError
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
#: no sky light). Its light pass casts no shadow (I = 1 for every particle): with g = 0.8 the
#: splat colour factor p(0)·scatter = 2.3 is capped at 1 (light/buffer.py), and a splat of
#: colour 1·I into a buffer of 1 leaves it at 1 (tests/test_shading_model.py).
MODELS: dict[str, dict] = {
    "harris": {},
    "calibrated": {"phase": "henyey-greenstein", "g": 0.8, "albedo": 0.09, "ambient": 0.007},
    # Fitted by benchmarks/fit_octaves.py on the fitting clouds of tests/references only (README,
    # "Multiple scattering by octaves"; shading/octaves.py): octave 0's g and albedo are the
    # medium's single scattering (HG 0.85; 0.9 / (τ·γ)), not fitted; fitting error 0.2295,
    # K = 3 the fewest octaves within 0.005 of the best (K = 2: 0.276, K = 4: 0.237).
    "octaves": {"phase": "henyey-greenstein", "g": 0.85, "albedo": 0.125, "ambient": 0.0,
                "octaves": 3, "octave_contribution": 0.5, "octave_extinction": 0.5,
                "octave_eccentricity": 0.65, "octave_forward": 0.55, "octave_depth": 0.5},
}
#: The octave model's fields: in a model's record (to_dict) only where the model is "octaves",
#: so every other model's manifests and reference keys stay as they were.
OCTAVE_FIELDS = ("octaves", "octave_contribution", "octave_extinction", "octave_eccentricity",
                 "octave_forward", "octave_depth", "octave_light")
#: How the octaves model lights its particles: "splats", Harris's light pass (one per octave);
#: "chords", each centre's optical depth summed over the puffs its line to the light crosses
#: (shading/light/chords.py).
OCTAVE_LIGHTS = ("splats", "chords")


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
    octaves: int = 1  #: K, octaves of multiple scattering (--model octaves)
    octave_contribution: float = 0.5  #: a: octave i contributes aⁱ
    octave_extinction: float = 0.5  #: b: octave i's extinction is scaled by bⁱ
    octave_eccentricity: float = 0.5  #: c: octave i's phase asymmetry is scaled by cⁱ
    #: f: the light pass's splat colour factor (forward in-scatter) for every octave, in place
    #: of Harris's min(p_i(0)·scatter, 1); None keeps Harris's
    octave_forward: float | None = None
    #: β: octave i ≥ 1 contributes aⁱ·(1 − T_k^β), T_k the cloud's transmittance along the
    #: light through particle k (light/through.py), so it vanishes as the optical depth → 0;
    #: None: aⁱ alone
    octave_depth: float | None = None
    octave_light: str = "splats"  #: one of OCTAVE_LIGHTS

    def __post_init__(self) -> None:
        if self.model == "octaves":
            check_octaves(self)
        elif self.octaves != 1:
            raise CloudbakeError(f"octaves = {self.octaves} is an option of the octaves model, "
                                 f"not of {self.model!r}")
        elif self.octave_light != "splats":
            raise CloudbakeError(f"octave light {self.octave_light!r} is an option of the "
                                 f"octaves model, not of {self.model!r}")

    @property
    def scatter(self) -> float:
        """a·τ·γ/(4π): the scatter factor (≈ 0.516 with the defaults)."""
        return self.albedo * self.extinction * self.solid_angle / (4.0 * math.pi)

    def to_dict(self) -> dict:
        out = asdict(self)
        if self.model != "octaves":
            for name in OCTAVE_FIELDS:
                del out[name]
        return out

    @classmethod
    def named(cls, model: str = "harris", **overrides) -> ModelParams:
        """The parameters of `model` (one of MODELS) with `overrides` on top."""
        return cls(**{**MODELS[model], **overrides, "model": model})


def check_octaves(params: ModelParams) -> None:
    """CloudbakeError unless K ≥ 1, 0 < a ≤ b ≤ 1 and 0 ≤ c ≤ 1 (a ≤ b keeps energy)."""
    a, b, c = params.octave_contribution, params.octave_extinction, params.octave_eccentricity
    if int(params.octaves) != params.octaves or params.octaves < 1:
        raise CloudbakeError(f"octaves must be a whole number ≥ 1, got {params.octaves}")
    if not 0.0 < b <= 1.0 or not 0.0 < a <= 1.0:
        raise CloudbakeError(f"octave contribution a = {a} and extinction b = {b} must lie in "
                             "(0, 1]")
    if a > b:
        raise CloudbakeError(f"octave contribution a = {a} exceeds the extinction scale b = {b}:"
                             " the octaves would add energy (a ≤ b)")
    if not 0.0 <= c <= 1.0:
        raise CloudbakeError(f"octave eccentricity c = {c} must lie in [0, 1]")
    forward = params.octave_forward
    if forward is not None and not 0.0 <= forward <= 1.0:
        raise CloudbakeError(f"octave forward factor f = {forward} must lie in [0, 1]")
    depth = params.octave_depth
    if depth is not None and not (math.isfinite(depth) and depth > 0.0):
        raise CloudbakeError(f"octave depth scale β = {depth} must be a positive number")
    if params.octave_light not in OCTAVE_LIGHTS:
        raise CloudbakeError(f"octave light {params.octave_light!r} is not one of "
                             f"{', '.join(OCTAVE_LIGHTS)}")
