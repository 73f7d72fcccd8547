"""Loading GLSL files from ``glsl/`` and compiling them into cached moderngl programs.

Defines are inserted right after the ``#version`` line, followed by ``#line 2`` so that the
compiler's line numbers still match the file; errors name the file and its line.
"""
from __future__ import annotations

import re
from typing import Mapping

import moderngl

from monkey_render import resources
from monkey_render.errors import ShaderError
from monkey_render.gl_context import GLContext

_VERSION = re.compile(r"^\s*#version\s+(\d+)")
_UNIFORM = re.compile(r"\buniform\s+\w+\s+(\w+)")
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# Mesa: "0:12(3): error: ..."; NVIDIA: "0(12) : error C0000: ...".
_MESA_LINE = re.compile(r"^\s*\d+:(\d+)\((\d+)\):\s*(.*)$")
_NVIDIA_LINE = re.compile(r"^\s*\d+\((\d+)\)\s*:\s*(.*)$")
_STAGES = ("vertex_shader", "geometry_shader", "fragment_shader")


def shader_source(name: str, defines: Mapping[str, object] | None = None) -> tuple[str, int]:
    """The text of ``glsl/<name>`` with ``defines`` inserted, and its ``#version`` number."""
    path = resources.shader_file(name)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ShaderError(f"glsl/{name}: cannot read shader: {exc}") from exc
    first, sep, rest = text.partition("\n")
    match = _VERSION.match(first)
    if not match:
        raise ShaderError(f"glsl/{name}:1: the first line must be #version, got {first!r}")
    if not defines:
        return text, int(match.group(1))
    lines = [first]
    for key, value in defines.items():
        if not _IDENT.match(key):
            raise ShaderError(f"glsl/{name}: bad define name {key!r}")
        lines.append(f"#define {key} {value}")
    lines.append("#line 2")
    return "\n".join(lines) + "\n" + rest, int(match.group(1))


def _first_error(log: str, files: Mapping[str, str]) -> str:
    """One line: ``glsl/<file>:<line>: <message>`` for the first error in moderngl's log."""
    stage = None
    for raw in log.splitlines():
        line = raw.strip()
        if line in _STAGES:
            stage = line
            continue
        m = _MESA_LINE.match(line)
        if m:
            return f"glsl/{files.get(stage, '?')}:{m.group(1)}:{m.group(2)}: {m.group(3)}"
        m = _NVIDIA_LINE.match(line)
        if m:
            return f"glsl/{files.get(stage, '?')}:{m.group(1)}: {m.group(2)}"
    names = ", ".join(f"glsl/{f}" for f in files.values())
    summary = " ".join(log.split())[:300]
    return f"{names}: {summary}"


class ShaderLibrary:
    """Compiles programs once per (files, defines) and keeps them until :meth:`release`."""

    def __init__(self, gl: GLContext):
        self._gl = gl
        self._glsl = gl.glsl_version()
        self._programs: dict[tuple, moderngl.Program] = {}
        self._declared: dict[int, frozenset[str]] = {}

    def program(self, vertex: str, fragment: str, geometry: str | None = None,
                defines: Mapping[str, object] | None = None) -> moderngl.Program:
        """The program of ``glsl/`` files ``vertex``, ``geometry`` and ``fragment``."""
        define_key = tuple(sorted((k, str(v)) for k, v in (defines or {}).items()))
        key = (vertex, geometry, fragment, define_key)
        cached = self._programs.get(key)
        if cached is not None:
            return cached
        files = {"vertex_shader": vertex, "fragment_shader": fragment}
        if geometry is not None:
            files["geometry_shader"] = geometry
        sources = {}
        for stage, name in files.items():
            text, version = shader_source(name, defines)
            if version > self._glsl:
                raise ShaderError(f"glsl/{name}: needs GLSL {version}, the context offers only "
                                  f"{self._glsl} ({self._gl.describe()['renderer']})")
            sources[stage] = text
        try:
            prog = self._gl.ctx.program(**sources)
        except moderngl.Error as exc:
            raise ShaderError(_first_error(str(exc), files)) from exc
        self._programs[key] = prog
        self._declared[prog.glo] = frozenset(
            name for text in sources.values() for name in _UNIFORM.findall(text))
        return prog

    def declared(self, program: moderngl.Program) -> frozenset[str]:
        """The uniform names ``program``'s source files declare (active or optimised away)."""
        return self._declared.get(program.glo, frozenset())

    def check_uniforms(self, program: moderngl.Program, names, who: str) -> None:
        """Refuse, once when a program is made, a uniform ``who`` means to set that none of the
        program's files declares: a misspelled name would otherwise be ignored silently
        (compilers drop unused uniforms, so 'not active' alone proves nothing)."""
        missing = sorted(set(names) - self.declared(program))
        if missing:
            raise ShaderError(f"{who} sets uniform {missing[0]!r}, which its shaders do not "
                              "declare (misspelled?)")

    def release(self) -> None:
        """Release every program; safe to call twice."""
        for prog in self._programs.values():
            prog.release()
        self._programs.clear()
        self._declared.clear()
