"""The command line as a user meets it: bad input gives one line, status 2, no files."""
from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from conftest import run_cli


def assert_one_line_error(proc, *words):
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("monkey-render: error: ")
    assert "Traceback" not in proc.stderr
    for word in words:
        assert word in lines[0]


@pytest.fixture
def bad_meshes(tmp_path):
    (tmp_path / "empty.obj").write_text("")
    (tmp_path / "corrupt.glb").write_bytes(b"glTF\x02\x00\x00\x00garbage-not-a-real-glb")
    (tmp_path / "noface.obj").write_text("v 0 0 0\nv 1 0 0\n")
    (tmp_path / "mesh.xyz").write_text("1 2 3\n")
    return tmp_path


@pytest.mark.parametrize("args, words", [
    (["--size", "0x0"], ["0x0"]),
    (["--size", "99999x10"], ["99999x10"]),
    (["--size", "big"], ["big"]),
    (["--frames", "0"], ["frames 0"]),
    (["--frames", "-2"], ["frames -2"]),
    (["--start", "-1"], ["start -1"]),
    (["--format", "tiff"], ["tiff"]),
    (["--backend", "vulkan"], ["vulkan"]),
    (["--scene", "no_such_scene"], ["no_such_scene"]),
    (["--mesh", "missing.obj"], ["missing.obj", "not found"]),
    (["--mesh", "empty.obj"], ["empty.obj"]),
    (["--mesh", "noface.obj"], ["noface.obj", "no triangles"]),
    (["--mesh", "corrupt.glb"], ["corrupt.glb"]),
    (["--mesh", "mesh.xyz"], ["mesh.xyz", "unsupported"]),
])
def test_bad_input_is_one_line_status_2_and_writes_nothing(bad_meshes, args, words):
    proc = run_cli(*args, "--quiet", "out", cwd=bad_meshes)
    assert_one_line_error(proc, *words)
    assert not (bad_meshes / "out").exists()


def test_unreadable_mesh(bad_meshes):
    if __import__("os").geteuid() == 0:
        locked = bad_meshes / "locked.obj"
        locked.mkdir()  # root reads any file; a folder named .obj is unreadable as a mesh
    else:
        locked = bad_meshes / "locked.obj"
        locked.write_text("v 0 0 0\n")
        locked.chmod(0)
    proc = run_cli("--mesh", str(locked), "-q", "out", cwd=bad_meshes)
    assert_one_line_error(proc, "locked.obj")
    assert not (bad_meshes / "out").exists()


def test_outdir_that_is_a_file(tmp_path):
    (tmp_path / "taken").write_text("keep me")
    proc = run_cli("-q", "--frames", "1", "taken", cwd=tmp_path)
    assert_one_line_error(proc, "taken", "not a folder")
    assert (tmp_path / "taken").read_text() == "keep me"


def test_outdir_that_cannot_be_written(tmp_path):
    (tmp_path / "file").write_text("")
    proc = run_cli("-q", "--frames", "1", "file/sub", cwd=tmp_path)
    assert_one_line_error(proc, "file/sub", "cannot write")


def test_bad_backend_from_environment(tmp_path):
    proc = run_cli("-q", "out", cwd=tmp_path, env={"MONKEY_RENDER_BACKEND": "metal"})
    assert_one_line_error(proc, "metal", "MONKEY_RENDER_BACKEND")


def test_default_job_writes_distinct_frames_and_render_is_the_same_command(tmp_path):
    proc = run_cli("--frames", "120", "--size", "64x48", "-q", "out", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    frames = sorted((tmp_path / "out").glob("frame_*"))
    assert [f.name for f in frames] == [f"frame_{k:04d}.png" for k in range(120)]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        *(f.name for f in frames), "manifest.jsonl"]
    assert len({hashlib.sha256(f.read_bytes()).hexdigest() for f in frames}) == 120
    proc = run_cli("render", "--frames", "2", "--start", "7", "--size", "64x48", "-q", "again",
                   cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    for name in ("frame_0007.png", "frame_0008.png"):
        assert (tmp_path / "again" / name).read_bytes() == (tmp_path / "out" / name).read_bytes()


def test_help_and_version():
    for args in (["--help"], ["render", "--help"], ["info", "--help"], ["verify", "--help"],
                 ["bench", "--help"]):
        proc = run_cli(*args)
        assert proc.returncode == 0 and "Usage:" in proc.stdout
    render_help = " ".join(run_cli("render", "--help").stdout.split())
    assert "Exit status: 0 every frame is in place" in render_help and "3 no usable OpenGL" in render_help
    proc = run_cli("--version")
    assert proc.returncode == 0 and "monkey-render, version" in proc.stdout


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_info_reports_backend_and_limits(backend):
    proc = run_cli("info", "--backend", backend)
    assert proc.returncode == 0, proc.stderr
    for key in (f"backend:  {backend}", "renderer:", "GL_MAX_GEOMETRY_OUTPUT_VERTICES:",
                "GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS:", "GL_MAX_SAMPLES:",
                "GL_MAX_RENDERBUFFER_SIZE:", "max planets:"):
        assert key in proc.stdout


def test_installed_command_runs_from_any_directory(tmp_path):
    import subprocess
    import sys

    exe = Path(sys.executable).parent / "monkey-render"  # the console script pip installed
    assert exe.is_file(), "install the package (pip install .) before running the tests"
    proc = subprocess.run([str(exe), "--frames", "1", "--size", "32x24", "-q", "o"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "o" / "frame_0000.png").is_file()
