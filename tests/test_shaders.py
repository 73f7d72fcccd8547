"""Shader loading: defines go after #version with #line, errors name the file and line."""
from __future__ import annotations

import pytest

from monkey_render import resources
from monkey_render.errors import ShaderError
from monkey_render.shaders import ShaderLibrary, shader_source


def test_defines_follow_version_and_line_directive_restores_numbering():
    text, version = shader_source("solar_system.geom.glsl", {"PLANETS": 5, "MAX_VERTICES": 18})
    lines = text.splitlines()
    assert version == 330
    assert lines[0] == "#version 330 core"
    assert lines[1:4] == ["#define PLANETS 5", "#define MAX_VERTICES 18", "#line 2"]
    original = resources.shader_file("solar_system.geom.glsl").read_text().splitlines()
    assert lines[4:] == original[1:]


def test_shipped_shaders_keep_the_reports_uniform_names():
    vert, _ = shader_source("solar_system.vert.glsl")
    geom, _ = shader_source("solar_system.geom.glsl")
    frag, _ = shader_source("solar_system.frag.glsl")
    for name in ("model", "view", "projection"):
        assert f"uniform mat4 {name};" in vert
    for decl in ("uniform mat4 translation;", "uniform vec4 direction;",
                 "uniform vec4 direction_invert;", "uniform vec4 point;"):
        assert decl in geom
    assert "uniform sampler2D diffuse;" in frag
    assert "float vdn = 0.4 - max(dot(v, n), 0.0);" in frag
    assert "gl_Position = gl_in[j].gl_Position + aux_direction*counter;" in geom


@pytest.fixture
def broken_glsl(tmp_path, monkeypatch):
    """A glsl/ folder with one shader whose error is on line 6 of its file."""
    (tmp_path / "ok.vert.glsl").write_text(
        "#version 330 core\nlayout(location=0) in vec3 p;\nvoid main(){ gl_Position = vec4(p, 1.0); }\n")
    (tmp_path / "broken.frag.glsl").write_text(
        "#version 330 core\n// line 2\nout vec4 c;\n// line 4\nvoid main(){\n  c = vec4(undefined_name);\n}\n")
    monkeypatch.setattr(resources, "shader_file", lambda name: tmp_path / name)
    return tmp_path


@pytest.mark.parametrize("defines", [None, {"A": 1, "B": 2, "C": 3}])
def test_compile_error_names_file_and_true_line(gl, broken_glsl, defines):
    lib = ShaderLibrary(gl)
    with pytest.raises(ShaderError) as info:
        lib.program("ok.vert.glsl", "broken.frag.glsl", defines=defines)
    message = str(info.value)
    assert message.startswith("glsl/broken.frag.glsl:6:")
    assert "undefined_name" in message
    lib.release()


def test_missing_version_line_is_refused(broken_glsl):
    (broken_glsl / "noversion.glsl").write_text("void main(){}\n#version 330\n")
    with pytest.raises(ShaderError, match="noversion.glsl:1: the first line must be #version"):
        shader_source("noversion.glsl", {"X": 1})


def test_programs_are_cached_by_files_and_defines(gl):
    lib = ShaderLibrary(gl)
    args = ("solar_system.vert.glsl", "solar_system.frag.glsl", "solar_system.geom.glsl")
    a = lib.program(*args, defines={"PLANETS": 3, "MAX_VERTICES": 12})
    b = lib.program(*args, defines={"MAX_VERTICES": 12, "PLANETS": 3})
    c = lib.program(*args, defines={"PLANETS": 2, "MAX_VERTICES": 9})
    assert a is b and a is not c
    lib.release()
    lib.release()


def test_a_misspelled_uniform_is_refused_when_the_program_is_made(gl):
    from monkey_render.effects.textured import Textured
    from monkey_render.errors import ShaderError
    from monkey_render.gpu_assets import AssetCache
    from monkey_render.scene import SceneObject
    from monkey_render.shaders import ShaderLibrary

    class Misspelled(Textured):
        uniforms = ("diffuse", "modell")

    shaders, assets = ShaderLibrary(gl), AssetCache(gl.ctx)
    try:
        with pytest.raises(ShaderError, match="uniform 'modell', which its shaders do not declare"):
            Misspelled(gl, shaders, assets, SceneObject(effect="textured"))
        effect = Textured(gl, shaders, assets, SceneObject(effect="textured"))
        with pytest.raises(ShaderError, match="'diffuse_map'"):
            effect.set("diffuse_map", 0)
    finally:
        assets.release()
        shaders.release()
