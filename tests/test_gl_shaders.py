"""GLSL sources and programs: defines put in after #version, line numbers kept, builds checked."""

from __future__ import annotations

import moderngl
import pytest

import cloudbake.shading.eye_pass as eye_pass_module
from cloudbake.gl.shaders import (
    build_compute_shader,
    build_program,
    load_shader,
    shader_source,
    with_defines,
)

SOURCE = "#version 430\nvoid main() {}\n"


def test_defines_go_after_the_version_line_then_line_two():
    text = with_defines(SOURCE, {"SIZE": 16, "FAST": None})
    assert text.splitlines() == ["#version 430", "#define SIZE 16", "#define FAST", "#line 2",
                                 "void main() {}"]
    assert with_defines(SOURCE, ["A", "B"]).splitlines()[1:3] == ["#define A", "#define B"]
    assert with_defines(SOURCE) == SOURCE


def test_a_source_without_its_version_line_is_refused():
    with pytest.raises(ValueError, match="#version"):
        with_defines("void main() {}\n", ["A"])


def test_sources_are_read_from_beside_their_module():
    text = load_shader(eye_pass_module.__file__, "eye_pass.vert.glsl")
    assert text.startswith("#version")
    assert shader_source(eye_pass_module.__file__, "eye_pass.vert.glsl", ["X"]).splitlines()[1] \
        == "#define X"


def test_programs_build_and_a_compile_error_is_moderngls(ctx):
    program = build_program(ctx, vertex_shader="#version 430\nin vec2 p;\n"
                                               "void main() { gl_Position = vec4(p, 0, 1); }\n",
                            fragment_shader="#version 430\nout vec4 c;\nvoid main() { c = "
                                            "vec4(1); }\n")
    assert "p" in program
    program.release()
    shader = build_compute_shader(ctx, "#version 430\nlayout(local_size_x = 1) in;\n"
                                       "void main() {}\n")
    shader.release()
    with pytest.raises(moderngl.Error):
        build_program(ctx, vertex_shader="#version 430\nvoid main() { undefined(); }\n")
