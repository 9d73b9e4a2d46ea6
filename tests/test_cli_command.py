"""cli/command.py: every command has one shape (--json, -q, -v; exit codes; errors as one
line, and as one JSON document with --json, whichever stage of parsing they come from)."""

from __future__ import annotations

import json
from pathlib import Path

import click
import pytest
from click.testing import CliRunner
from cloudbake.cli.command import CloudbakeCommand, Run
from cloudbake.cli.main import cli

from cloudbake.errors import CloudbakeError

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def test_every_command_takes_the_output_flags():
    for name, command in cli.commands.items():
        flags = {opt for p in command.params for opt in p.opts}
        assert {"--json", "-q", "--quiet", "-v", "--verbose"} <= flags, name
        assert isinstance(command, CloudbakeCommand), name


@pytest.mark.parametrize("args, words", [
    (["bake", "x.usda", "-o", "out", "--bogus"], "No such option '--bogus'"),  # parsing
    (["bake", "x.usda", "-o", "out", "--tile", "7x"], "Invalid value for '--tile'"),  # value
    (["bake", "x.usda", "--json"], "Missing option '-o'"),  # a required option
    (["fly", "x.usda", "-o", "out", "--size", "12"], "expected WxH"),
    (["view", "out", "--size", "0x5"], "width and height must be positive"),
    (["bench", "nosuch"], "'nosuch' is not one of"),
    (["bake", "x.usda", "-o", "o", "--g", "0.5"], "henyey-greenstein"),  # in the callback
])
def test_usage_errors_are_json_documents_with_json(args, words):
    result = invoke(*args, "--json") if "--json" not in args else invoke(*args)
    assert result.exit_code == 2, result.output
    document = json.loads(result.stdout)
    assert document["exit_code"] == 2 and words in document["error"]["message"], document
    assert words in result.stderr
    plain = invoke(*[a for a in args if a != "--json"])
    assert plain.exit_code == 2 and plain.stdout == ""  # without --json: stderr only


def test_a_folder_named_json_is_not_the_flag():
    """`-o --json` names an output folder; the error that follows is no JSON document."""
    result = invoke("bake", "missing.usda", "-o", "--json", "--bogus")
    assert result.exit_code == 2 and result.stdout == ""


def test_bad_input_is_one_line_and_exit_1_for_every_reader(tmp_path):
    missing = tmp_path / "none.usda"
    for args in (["bake", missing, "-o", tmp_path / "o"], ["inspect", missing],
                 ["shade", missing, "-o", tmp_path / "l.usda"],
                 ["fly", missing, "-o", tmp_path / "f", "--size", "64x36"]):
        result = invoke(*args, "--json")
        assert result.exit_code == 1, (args, result.output)
        assert result.stderr.strip().count("\n") == 0 and "Traceback" not in result.output
        assert json.loads(result.stdout)["error"]["file"] == str(missing), args


def test_quiet_and_verbose_reach_the_log(tmp_path):
    stage = tmp_path / "c.usda"
    assert invoke("generate", "cumulus", "-o", stage, "--particles", "50", "-q").exit_code == 0
    small = ["--frames", "2", "--tile", "32", "--format", "png"]
    loud = invoke("bake", stage, "-o", tmp_path / "loud", *small, "-v")
    quiet = invoke("bake", stage, "-o", tmp_path / "quiet", *small, "-q")
    assert loud.exit_code == quiet.exit_code == 0
    assert "cloudbake: cumulus: light pass:" in loud.stderr, loud.stderr
    assert quiet.stdout == "" and quiet.stderr == ""


def test_a_command_of_our_own_gets_the_run_and_the_exit_codes():
    seen = []

    @click.command(cls=CloudbakeCommand)
    @click.option("--fail", is_flag=True)
    def probe(run: Run, fail):
        seen.append(run)
        if fail:
            raise CloudbakeError("no such cloud", file="a.usda", prim="/World/c")
        run.emit({"ok": True}, lambda r: "all good")

    ok = CliRunner().invoke(probe, ["-q", "-v"])
    assert ok.exit_code == 0 and ok.stdout == "" and seen[-1] == Run(False, True, 1)
    words = CliRunner().invoke(probe, [])
    assert words.stdout == "all good\n" and seen[-1].progress
    bad = CliRunner().invoke(probe, ["--fail", "--json"])
    assert bad.exit_code == 1 and not seen[-1].progress
    assert json.loads(bad.stdout)["error"] == {"message": "error: a.usda: /World/c: no such "
                                               "cloud", "file": "a.usda", "prim": "/World/c"}
    assert bad.stderr == "cloudbake: error: a.usda: /World/c: no such cloud\n"


def test_bench_lists_its_registry():
    from cloudbake.bench.names import BENCHMARK_NAMES
    from cloudbake.bench.run import BENCHMARKS

    assert tuple(BENCHMARKS) == BENCHMARK_NAMES  # the CLI's choices are the registry's names
    result = invoke("bench", "--list", "--json")
    assert result.exit_code == 0, result.output
    listed = json.loads(result.stdout)["benchmarks"]
    assert [b["name"] for b in listed] == list(BENCHMARK_NAMES)
    assert [b["name"] for b in listed if b["by_default"]] == ["light-pass", "bake", "scale",
                                                             "accuracy"]
    text = invoke("bench", "--list").stdout
    assert all(name in text for name in BENCHMARK_NAMES)
