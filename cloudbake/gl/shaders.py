"""GLSL sources: read from the .glsl files beside a module, with #defines put in one way.

As moderngl-window's ShaderSource does, defines go right after the `#version` line (GLSL allows
nothing before it), followed by `#line 2`, so the compiler's messages give the line numbers of
the .glsl file, not of the text with the defines in.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

import moderngl

from cloudbake.interrupt import held

Defines = Mapping[str, object] | Iterable[str]


def load_shader(here: str, name: str) -> str:
    """The text of a .glsl file beside the module `here` (pass __file__)."""
    return (Path(here).parent / name).read_text(encoding="utf-8")


def with_defines(source: str, defines: Defines = ()) -> str:
    """`source` with `#define NAME VALUE` (or bare `#define NAME`) lines after its `#version`.

    `defines`: a mapping NAME → value (None for a bare define) or an iterable of bare names.
    """
    items = defines.items() if isinstance(defines, Mapping) else ((d, None) for d in defines)
    lines = [f"#define {name}" if value is None else f"#define {name} {value}"
             for name, value in items]
    if not lines:
        return source
    version, newline, rest = source.partition("\n")
    if not version.startswith("#version"):
        raise ValueError("a GLSL source must start with its #version line")
    return "\n".join([version, *lines, "#line 2"]) + newline + rest


def shader_source(here: str, name: str, defines: Defines = ()) -> str:
    """load_shader(here, name) with `defines` put in (see with_defines)."""
    return with_defines(load_shader(here, name), defines)


def build_program(ctx: moderngl.Context, **shaders: str) -> moderngl.Program:
    """ctx.program(**shaders), with SIGINT and SIGTERM held until it has returned.

    moderngl 5.13 builds a program's members by calling back into Python and does not check
    those calls for an error; a signal raised there as `Interrupted` left it storing NULL in a
    dict, a SIGSEGV instead of exit 130 (tests/test_interrupt.py, one run in two in CI).
    """
    with held():
        return ctx.program(**shaders)


def build_compute_shader(ctx: moderngl.Context, source: str) -> moderngl.ComputeShader:
    """ctx.compute_shader(source), with signals held as in build_program()."""
    with held():
        return ctx.compute_shader(source)
