"""Context creation: OSMesa matches EGL; failures name what was tried and what to install."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from monkey_render import gl_context
from monkey_render.errors import ConfigError, ContextError

from conftest import run_cli


def test_osmesa_renders_the_same_frame_as_egl(tmp_path):
    frames = {}
    for backend in ("egl", "osmesa"):
        proc = run_cli("--backend", backend, "--frames", "1", "--start", "25", "--size", "320x240",
                       "-q", backend, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        frames[backend] = np.asarray(Image.open(tmp_path / backend / "frame_0025.png"), dtype=int)
    # Both are Mesa llvmpipe here; allow rounding and rare edge flips (0.1% of pixels).
    diff = np.abs(frames["egl"] - frames["osmesa"]).max(axis=2)
    assert np.count_nonzero(diff > 1) <= 0.001 * diff.size
    assert frames["egl"].max() > 100  # a real picture, not two blank frames


def test_all_backends_failing_names_each_reason_and_package(monkeypatch):
    def broken(name):
        def create(device):
            raise OSError(f"{name} is broken in this test")
        return create

    monkeypatch.setattr(gl_context, "_CREATORS", {"egl": broken("egl"), "osmesa": broken("osmesa")})
    with pytest.raises(ContextError) as info:
        gl_context.create_context("auto")
    message = str(info.value)
    assert "egl: egl is broken" in message and "osmesa: osmesa is broken" in message
    assert "libegl1 libgl1-mesa-dri" in message and "libosmesa6" in message
    assert "\n" not in message


def test_backend_names_are_checked(monkeypatch):
    with pytest.raises(ConfigError, match="'dx12'"):
        gl_context.resolve_backend("dx12")
    monkeypatch.setenv("MONKEY_RENDER_BACKEND", "OSMesa")
    assert gl_context.resolve_backend(None) == "osmesa"
    monkeypatch.delenv("MONKEY_RENDER_BACKEND")
    assert gl_context.resolve_backend(None) == "auto"


def test_context_reports_limits(gl):
    limits = gl.limits()
    assert limits["GL_MAX_GEOMETRY_OUTPUT_VERTICES"] >= 256  # GL 3.3 minimum
    assert limits["GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS"] >= 1024
    assert gl.ctx.version_code >= 330
    assert gl.glsl_version() >= 330


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_release_is_safe_twice(backend):
    # In a fresh process: a second context would change which one is current in this one.
    import subprocess
    import sys

    code = ("from monkey_render.gl_context import create_context\n"
            f"c = create_context({backend!r}); c.release(); c.release(); print('released')")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0 and "released" in proc.stdout, proc.stderr
