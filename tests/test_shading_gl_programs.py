"""The shading layer's program cache: built once per context and key."""

from __future__ import annotations

from cloudbake.shading.gl_programs import cached


def test_a_program_is_built_once_per_key(ctx):
    built = []

    def build():
        built.append(ctx.program(vertex_shader="#version 430\nvoid main() { gl_Position = "
                                               "vec4(0); }\n"))
        return built[-1]

    program = cached(ctx, "test-gl-programs", build)
    assert cached(ctx, "test-gl-programs", build) is program and len(built) == 1
    assert cached(ctx, "test-gl-programs-other", build) is not program and len(built) == 2
