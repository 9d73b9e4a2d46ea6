"""Options: config file, command-line overrides and the one schema that checks both."""

from __future__ import annotations

import pytest

from cloudbake.config import BakeOptions, load_config, resolve_options
from cloudbake.errors import CloudbakeError
from cloudbake.schemas import validation_errors
from cloudbake.tolerances import TOL


def test_defaults_match_the_spec():
    options = resolve_options()
    assert options == BakeOptions()
    assert options.layout == "hemi-octahedral"
    assert options.frames == "auto" and options.tile == "auto"
    assert options.format == ("png", "exr") and options.alpha == "straight"
    assert options.model.extinction == 80 and options.model.solid_angle == 0.09
    assert options.model.scatter == pytest.approx(0.515662, rel=TOL.printed)  # a·τ·γ/(4π)


def test_command_line_wins_over_config(tmp_path):
    path = tmp_path / "bake.toml"
    path.write_text('[bake]\ntile = 128\nframes = 8\n[model]\nphase = "isotropic"\n')
    options = resolve_options(load_config(path), {"bake": {"tile": 64, "frames": None}})
    assert options.tile == 64  # the command line
    assert options.frames == 8  # the file, since the command line left it unset
    assert options.model.phase == "isotropic"


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[bake]\ntile = 3\n", "bake.tile"),
        ('[bake]\nlayout = "cube"\n', "bake.layout"),
        ("[model]\nalbedo = 1.5\n", "model.albedo"),
        ("[bake]\nunknown = 1\n", "bake"),
        ("[view]\nfov = 0\n", "view.fov"),
    ],
)
def test_bad_config_names_the_file_and_key(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(CloudbakeError) as info:
        load_config(path)
    message = str(info.value)
    assert str(path) in message and key in message


def test_not_toml_and_missing_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[bake\n")
    with pytest.raises(CloudbakeError, match="not valid TOML"):
        load_config(path)
    with pytest.raises(CloudbakeError, match="not found"):
        load_config(tmp_path / "absent.toml")


def test_bad_override_is_refused():
    with pytest.raises(CloudbakeError, match="bake.supersample"):
        resolve_options(None, {"bake": {"supersample": 0}})


def test_explicit_layout_needs_directions():
    with pytest.raises(CloudbakeError, match="directions"):
        resolve_options({"bake": {"layout": "explicit"}})
    options = resolve_options({"bake": {"layout": "explicit", "directions": [[0, 1, 0]]}})
    assert options.directions == ((0.0, 1.0, 0.0),)


def test_settings_round_trip_through_the_schema():
    settings = BakeOptions().settings()
    document = {
        "bake": {k: v for k, v in settings.items()
                 if k not in ("view", "model") and v not in (None, [], ())},
        "view": {k: v for k, v in settings["view"].items() if v is not None},
        "model": settings["model"],
    }
    assert validation_errors(document, "config") == []
    assert resolve_options(document).settings() == settings
