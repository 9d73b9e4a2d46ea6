"""The model-option configs in examples/models/ are valid and select what their names say."""

from __future__ import annotations

from pathlib import Path

import pytest

from cloudbake.api import options_from

MODELS = Path(__file__).resolve().parent.parent / "examples" / "models"
EXPECTED = {  # name → (phase, attenuation)
    "harris": ("rayleigh", True),
    "no_attenuation": ("rayleigh", False),
    "isotropic": ("isotropic", True),
    "forward_peaked": ("henyey-greenstein", True),
}


def test_every_option_has_a_config():
    assert sorted(p.stem for p in MODELS.glob("*.toml")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_config_selects_its_option(name):
    model = options_from(str(MODELS / f"{name}.toml")).model
    assert (model.phase, model.attenuation) == EXPECTED[name]
    assert model.model == "harris"  # the paper's model throughout; only the options change
    if model.phase == "henyey-greenstein":
        assert model.g > 0  # forward-peaked
