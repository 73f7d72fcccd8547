"""Shared fixtures. The ``gl`` fixture is the only place the tests create a GL context."""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from monkey_render.gl_context import create_context
from monkey_render.scene_loader import load_scene

REPO = Path(__file__).resolve().parent.parent
GOLDEN = REPO / "golden"


@pytest.fixture(scope="session")
def gl():
    context = create_context("egl")
    yield context
    context.release()


@pytest.fixture(autouse=True)
def _no_gl_error_left(request):
    """A test that used the context must leave no GL error behind."""
    yield
    if "gl" in request.fixturenames:
        context = request.getfixturevalue("gl")
        assert context.ctx.error == "GL_NO_ERROR"


@pytest.fixture(scope="session")
def reference_scene():
    return load_scene("solar_system")


def run_cli(*args: str, cwd: Path | None = None, env: dict | None = None) -> subprocess.CompletedProcess:
    """Run ``python -m monkey_render ARGS`` in a fresh process, as a user would: by default
    outside the checkout, so that the installed package is what runs, not the source tree."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    if cwd is None:
        cwd = Path(tempfile.gettempdir())
    return subprocess.run([sys.executable, "-m", "monkey_render", *args], cwd=cwd, env=full_env,
                          capture_output=True, text=True, timeout=600)


def start_cli(*args: str, cwd: Path | None = None, **popen) -> subprocess.Popen:
    """Start ``python -m monkey_render ARGS`` in the background, outside the checkout unless
    ``cwd`` is given (as :func:`run_cli`)."""
    return subprocess.Popen([sys.executable, "-m", "monkey_render", *args],
                            cwd=cwd if cwd is not None else Path(tempfile.gettempdir()), **popen)
