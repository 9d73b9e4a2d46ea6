"""bake-many without Dask: which assets a run has, their names, the jobs file, the key."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from cloudbake import __version__
from cloudbake.config import BakeOptions, resolve_options
from cloudbake.digest import input_digest
from cloudbake.errors import CloudbakeError
from cloudbake.many.assets import collect_assets
from cloudbake.many.keys import bake_key, layered_options, output_key
from cloudbake.schemas import validation_errors


def _touch(path: Path, text: str = "#usda 1.0\n") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_folders_give_every_usd_file_inside_sorted(tmp_path):
    for name in ["b.usdc", "a.usda", "sub/c.usdz", "d.USD", "notes.txt", ".hidden/e.usda"]:
        _touch(tmp_path / "lib" / name)
    assets = collect_assets([str(tmp_path / "lib")])
    names = [Path(a.input).relative_to(tmp_path / "lib").as_posix() for a in assets]
    assert names == ["a.usda", "b.usdc", "d.USD", "sub/c.usdz"]
    assert [a.name for a in assets] == ["a", "b", "d", "c"]


def test_a_file_and_its_folder_bake_it_once(tmp_path):
    a = _touch(tmp_path / "lib" / "a.usda")
    assert [x.name for x in collect_assets([str(a), str(tmp_path / "lib")])] == ["a"]


def test_clashing_names_are_unique_and_do_not_depend_on_order(tmp_path):
    one, two = _touch(tmp_path / "x" / "cloud.usda"), _touch(tmp_path / "y" / "cloud.usdc")
    solo = _touch(tmp_path / "z" / "solo.usda")
    forward = {a.input: a.name for a in collect_assets([str(one), str(two), str(solo)])}
    backward = {a.input: a.name for a in collect_assets([str(solo), str(two), str(one)])}
    assert forward == backward
    assert forward[str(solo)] == "solo"
    names = {forward[str(one)], forward[str(two)]}
    assert len(names) == 2 and all(n.startswith("cloud-") for n in names)
    # the suffix is the resolved path's digest: independent of the rest of the run
    tag = hashlib.sha256(str(one.resolve()).encode()).hexdigest()[:8]
    assert forward[str(one)] == f"cloud-{tag}"


def test_names_that_only_differ_in_case_or_take_bake_manys_own_clash(tmp_path):
    a, b = _touch(tmp_path / "p" / "Cloud.usda"), _touch(tmp_path / "q" / "cloud.usda")
    logs = _touch(tmp_path / "logs.usda")
    names = [x.name for x in collect_assets([str(a), str(b), str(logs)])]
    assert len({n.lower() for n in names}) == 3
    assert "logs" not in names and names[2].startswith("logs-")


def test_jobs_file_inputs_names_and_overrides(tmp_path):
    _touch(tmp_path / "clouds" / "a.usda")
    _touch(tmp_path / "clouds" / "b.usda")
    jobs = tmp_path / "jobs.toml"
    jobs.write_text('[[asset]]\ninput = "clouds/a.usda"\nname = "hero"\n'
                    '[asset.bake]\ntile = 64\n\n'
                    '[[asset]]\ninput = "clouds/b.usda"\n')
    assets = collect_assets([], str(jobs))
    assert [a.name for a in assets] == ["hero", "b"]
    assert Path(assets[0].input) == tmp_path / "clouds" / "a.usda"
    assert assets[0].overrides == {"bake": {"tile": 64}} and assets[1].overrides == {}


@pytest.mark.parametrize("text, message", [
    ('[[asset]]\nname = "x"\n', "'input' is a required property"),
    ('[[asset]]\ninput = "a.usda"\n[asset.bake]\ntile = "big"\n', "asset 1 (a.usda)"),
    ('[[asset]]\ninput = "a.usda"\nname = "x"\n[[asset]]\ninput = "b.usda"\nname = "X"\n',
     "both named 'x'"),
    ('[[asset]]\ninput = "a.usda"\nname = "logs"\n', "cannot be named 'logs'"),
    ("[[asset]\n", "not valid TOML"),
])
def test_bad_jobs_file_is_one_clear_error(tmp_path, text, message):
    jobs = tmp_path / "jobs.toml"
    jobs.write_text(text)
    with pytest.raises(CloudbakeError) as caught:
        collect_assets([], str(jobs))
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_empty_folder_and_empty_run_are_errors(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(CloudbakeError, match="no .usd"):
        collect_assets([str(tmp_path / "empty")])
    with pytest.raises(CloudbakeError, match="nothing to bake"):
        collect_assets([])


def test_layers_win_in_order_and_none_leaves_the_layer_below():
    config = {"bake": {"tile": 16, "max_atlas": 4096}, "view": {"fov": 45.0}}
    options = layered_options(config, {"bake": {"tile": 32, "max_atlas": None}},
                              {"bake": {"tile": 64}})
    assert (options.tile, options.max_atlas, options.view.fov) == (64, 4096, 45.0)
    with pytest.raises(CloudbakeError):
        layered_options({}, {"bake": {"tile": "big"}})


def test_key_changes_with_input_options_and_version(tmp_path):
    stage = _touch(tmp_path / "a.usda", "#usda 1.0\n# one\n")
    digest = input_digest(stage)
    assert digest == hashlib.sha256(stage.read_bytes()).hexdigest()
    settings = BakeOptions().settings()
    key = bake_key(digest, settings)
    assert key == bake_key(digest, json.loads(json.dumps(settings)))  # as read from a report
    assert key != bake_key(digest, resolve_options(None, {"bake": {"tile": 64}}).settings())
    assert key != bake_key(hashlib.sha256(b"other").hexdigest(), settings)
    assert key != bake_key(digest, settings, version=__version__ + ".post1")


def test_output_key_reads_the_report_and_none_without_one(tmp_path):
    settings = BakeOptions().settings()
    report = {"cloudbake": {"version": __version__}, "input": {"sha256": "ab" * 32},
              "settings": settings}
    (tmp_path / "out").mkdir()
    assert output_key(tmp_path / "out") is None
    (tmp_path / "out" / "report.json").write_text(json.dumps(report))
    assert output_key(tmp_path / "out") == bake_key("ab" * 32, settings)
    (tmp_path / "out" / "report.json").write_text("{not json")
    assert output_key(tmp_path / "out") is None


def test_jobs_and_summary_schemas_are_valid_schemas():
    import jsonschema

    from cloudbake.schemas import load_schema

    for name in ("jobs", "summary"):
        jsonschema.Draft202012Validator.check_schema(load_schema(name))
    assert validation_errors({"asset": [{"input": "a.usda", "color": 1}]}, "jobs")


@pytest.mark.slow  # a whole CLI process
def test_without_dask_bake_many_is_one_line_and_exit_1(tmp_path):
    import subprocess
    import sys

    _touch(tmp_path / "a.usda")
    # importing a module whose sys.modules entry is None raises ImportError: Dask "missing"
    code = ("import sys; sys.modules['distributed'] = None; from cloudbake.cli.main import cli; "
            f"cli(['bake-many', {str(tmp_path / 'a.usda')!r}, '-o', {str(tmp_path / 'out')!r}])")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=Path(__file__).parent.parent)
    assert run.returncode == 1
    assert run.stderr.strip() == ("cloudbake: error: bake-many needs Dask distributed: "
                                  "pip install 'cloudbake[many]' (or run: bash tools/setup.sh)")
    assert not (tmp_path / "out").exists()
