"""Shared fixtures. The GL context is made here and nowhere else in the tests."""

from __future__ import annotations

import pytest

from cloudbake.gl.context import shared_context


def pytest_addoption(parser):
    parser.addoption("--untouched", action="store_true",
                     help="fail, listing them, where a module of cloudbake/ or cli/ was not "
                          "exercised by the selected tests (tests/touched.py)")


def pytest_configure(config):
    if config.getoption("--untouched"):
        if getattr(config.option, "numprocesses", None):
            raise pytest.UsageError("--untouched traces the tests in this process: add -n 0")
        from tests.touched import Touched

        config.pluginmanager.register(Touched(), "untouched")


@pytest.fixture
def ctx():
    """The GL context; fails the test if a GL error is pending before or after it."""
    context = shared_context()
    before = context.error
    assert before == "GL_NO_ERROR", f"GL error pending before the test: {before}"
    _reset_state(context)
    yield context
    after = context.error
    assert after == "GL_NO_ERROR", f"GL error left pending by the test: {after}"
    _reset_state(context)


def _reset_state(context) -> None:
    """The GL state every test starts from, as moderngl's own conftest resets it: nothing
    enabled, no scissor, the eye pass's premultiplied blend."""
    context.enable_only(context.NOTHING)
    context.scissor = None
    context.blend_func = context.ONE, context.ONE_MINUS_SRC_ALPHA


@pytest.fixture
def float_target(ctx):
    """make(width, height=width) → a cleared FloatTarget, released after the test."""
    from cloudbake.gl.target import FloatTarget

    made = []

    def make(width: int, height: int | None = None) -> FloatTarget:
        target = FloatTarget(ctx, width, height)
        target.clear()
        made.append(target)
        return target

    yield make
    for target in made:
        target.release()


@pytest.fixture
def validate_outputs():
    """Checks a bake folder holds every output README "Output" lists, valid against the schemas."""
    import json
    from pathlib import Path

    from pxr import Usd

    from cloudbake.schemas import validation_errors

    def check(out: Path) -> dict:
        report = json.loads((out / "report.json").read_text())
        assert validation_errors(report, "report") == []
        assert (out / "particles.usda").is_file()
        assert Usd.Stage.Open(str(out / "particles.usda"))
        atlas_files = {"atlas.json"} | {f"atlas.{f}" for f in report["settings"]["format"]}
        packing = report.get("packing")
        if packing:  # --pack: one atlas at the top, each cloud a region of it
            assert atlas_files <= {p.name for p in out.iterdir()}, out
            manifest = json.loads((out / "atlas.json").read_text())
            assert validation_errors(manifest, "manifest") == []
            assert manifest["meta"]["size"] == packing["atlas"]
        for cloud in report["clouds"]:
            folder = out / cloud["name"]
            wanted = {"particles.glb", "preview.png"} | (set() if packing else atlas_files)
            assert wanted <= {p.name for p in folder.iterdir()}, folder
            if packing:
                assert {"w": cloud["region"]["w"], "h": cloud["region"]["h"]} == cloud["atlas"]
                continue
            manifest = json.loads((folder / "atlas.json").read_text())
            assert validation_errors(manifest, "manifest") == []
            assert manifest["meta"]["size"] == cloud["atlas"]
        listed = set(report["outputs"])
        on_disk = {str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()}
        assert listed == on_disk
        return report

    return check


@pytest.fixture(scope="module")
def mitsuba():
    """Mitsuba 3 (the `reference` extra), or the test is skipped saying so."""
    from cloudbake.errors import CloudbakeError
    from cloudbake.reference.pathtrace import load_mitsuba

    try:
        return load_mitsuba()
    except CloudbakeError as exc:
        pytest.skip(f"mitsuba not importable ({exc}): path-traced reference not checked")
