"""Hostile input and faults: always exit 2 (bad input) or 1, one line, never a traceback, a
hang or unbounded memory."""
from __future__ import annotations

import os
import random

import pytest

from conftest import run_cli


def one_line(proc, status=2):
    assert proc.returncode == status, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("monkey-render: error: "), proc.stderr
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr
    return lines[0]


@pytest.mark.parametrize("toml, words", [
    ("[camera]\nup = [0.0, 0.0, 1.0]\n", "no usable view matrix"),             # up along forward
    ("[camera]\nup = [1e-300, 1e-300, 0.0]\n", "no usable view matrix"),       # near-zero up
    ("[camera]\nfov_y_deg = 1e-30\n", "camera.fov_y_deg = 1e-30"),
    ("[camera]\nfov_y_deg = 179.9999999\n", "camera.fov_y_deg"),
    ("[camera]\nnear = 1e-300\n", "no usable projection matrix"),
    ("[timeline]\nstep = 1e300\n", "no usable model matrix"),
    ("[[objects]]\n[objects.transform]\nposition = [1e300, 0.0, 0.0]\n", "no usable model matrix"),
    ("[[objects]]\n[objects.transform]\nrotation_rate = [1e300, 0.0, 0.0]\n", "no usable model matrix"),
])
def test_numbers_that_overflow_in_the_computation_are_refused(tmp_path, toml, words):
    scene = tmp_path / "s.toml"
    scene.write_text(toml)
    line = one_line(run_cli("--scene", str(scene), "--frames", "3", "-q", "out", cwd=tmp_path))
    assert words in line
    assert not (tmp_path / "out").exists()


def test_a_start_of_hundreds_of_digits(tmp_path):
    line = one_line(run_cli("--start", "9" * 300, "-q", "out", cwd=tmp_path))
    assert "above 99999999" in line


@pytest.mark.parametrize("make, option, words", [
    (lambda p: os.mkfifo(p), "--scene", "not a regular file"),
    (lambda p: os.mkfifo(p), "--mesh", "not a regular file"),
    (None, "--scene", "not a regular file"),  # /dev/zero
    (lambda p: p.write_bytes(b"# x\n" * 300_000), "--scene", "more than the 1048576 allowed"),
])
def test_fifos_devices_and_huge_files_never_hang_or_eat_memory(tmp_path, make, option, words):
    path = tmp_path / ("s.toml" if option == "--scene" else "m.obj")
    if make is None:
        path = "/dev/zero"
    else:
        make(path)
    line = one_line(run_cli(option, str(path), "-q", "out", cwd=tmp_path))
    assert words in line


def test_a_fifo_as_a_texture_or_an_image_to_compare(tmp_path):
    fifo = tmp_path / "t.png"
    os.mkfifo(fifo)
    scene = tmp_path / "s.toml"
    scene.write_text(f'[[objects]]\ntexture = "{fifo}"\n')
    assert "not a regular file" in one_line(run_cli("--scene", str(scene), "-q", "out", cwd=tmp_path))
    ok = tmp_path / "ok"
    assert run_cli("--scene", "solar_system", "--size", "32x24", "--frames", "1", "-q", str(ok)).returncode == 0
    assert "not a regular file" in one_line(run_cli("compare", str(ok / "frame_0000.png"), str(fifo)))


def test_an_image_declaring_too_many_pixels_is_refused_before_decoding(tmp_path):
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 50000, 50000, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(b"\x00" * 1000)) + chunk(b"IEND", b""))
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(png)
    scene = tmp_path / "s.toml"
    scene.write_text(f'[[objects]]\ntexture = "{bomb}"\n')
    line = one_line(run_cli("--scene", str(scene), "-q", "out", cwd=tmp_path))
    # OpenImageIO's own check (header against file size) or ours (a pixel cap) refuses it.
    assert "50000x50000 pixels" in line or "png header claims a" in line


@pytest.mark.parametrize("data, words", [
    (b"a = " + b"[" * 1000 + b"]" * 1000 + b"\n", "nested too deeply"),
    (b"\xff\xfe[output]\n", "not UTF-8"),
])
def test_nasty_toml(tmp_path, data, words):
    scene = tmp_path / "s.toml"
    scene.write_bytes(data)
    assert words in one_line(run_cli("--scene", str(scene), "-q", "out", cwd=tmp_path))


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_bytes(b"\xef\xbb\xbf[output]\nsize = [32, 24]\n")
    proc = run_cli("--scene", str(scene), "--frames", "1", "-q", "out", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr


def test_a_truncated_binary_stl_says_so(tmp_path):
    import trimesh

    full = tmp_path / "box.stl"
    trimesh.creation.box().export(full)
    cut = tmp_path / "cut.stl"
    cut.write_bytes(full.read_bytes()[:300])
    line = one_line(run_cli("--mesh", str(cut), "-q", "out", cwd=tmp_path))
    assert "the binary STL is truncated: 12 triangles need 684 bytes, the file has 300" in line


def test_impossible_file_names(tmp_path):
    assert "File name too long" in one_line(run_cli("--mesh", "x" * 300 + ".obj", "-q", "out",
                                                    cwd=tmp_path))
    scene = tmp_path / "s.toml"
    scene.write_text('[[objects]]\nmesh = "a\\u0000b.obj"\n')  # argv cannot hold a NUL: TOML can
    assert "NUL byte" in one_line(run_cli("--scene", str(scene), "-q", "out", cwd=tmp_path))
    assert "OUTPUT" in one_line(run_cli("-q", "", cwd=tmp_path))
    assert os.listdir(tmp_path) == ["s.toml"]  # nothing was written into the working folder


# A seeded fuzz of the scene loader and the mesh loader: random and mutated bytes must give a
# render or exit 2 with one line, never a traceback.
SEED_SCENE = (b"[output]\nsize = [32, 24]\nsamples = 1\n[camera]\nposition = [0.0, 0.0, -5.0]\n"
              b"fov_y_deg = 50.0\n[timeline]\nstart = 1.0\nstep = 0.02\n[[objects]]\neffect = "
              b"\"solar_system\"\n[objects.transform]\nscale = [0.6, 0.6, 0.6]\n"
              b"[objects.solar_system]\nplanets = 3\n")
SEED_OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 2 3 4\n"


def _mutate(rng: random.Random, data: bytes) -> bytes:
    b = bytearray(data)
    for _ in range(rng.randint(1, 6)):
        op = rng.randrange(4)
        i = rng.randrange(len(b) + 1)
        if op == 0 and b:
            b[min(i, len(b) - 1)] = rng.randrange(256)
        elif op == 1:
            b[i:i] = rng.choice([b"9" * 40, b"-", b"1e999", b"[", b"]", b"\n[[objects]]\n", b"nan",
                                 b"\x00", b"=", b'"', b"0"])
        elif op == 2 and b:
            del b[i:i + rng.randint(1, 8)]
        else:
            b[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 5)))
    return bytes(b)


def test_fuzzed_scenes_and_meshes_render_or_fail_in_one_line(tmp_path):
    rng = random.Random(20261214)
    for n in range(24):
        scene = tmp_path / f"s{n}.toml"
        mesh = tmp_path / f"m{n}.obj"
        scene.write_bytes(_mutate(rng, SEED_SCENE))
        mesh.write_bytes(_mutate(rng, SEED_OBJ))
        for args in (["--scene", str(scene)], ["--scene", "solar_system", "--size", "32x24",
                                                "--mesh", str(mesh)]):
            proc = run_cli(*args, "--frames", "1", "-q", str(tmp_path / f"o{n}"), cwd=tmp_path)
            assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr, \
                (args, proc.stderr)
            if proc.returncode != 0:
                one_line(proc)


def test_a_size_the_driver_cannot_allocate_is_refused(tmp_path):
    proc = run_cli("--size", "16384x16384", "--format", "exr", "--frames", "1", "-q", "out",
                   cwd=tmp_path)
    line = one_line(proc)
    assert "size 16384x16384: this context cannot make a float render target" in line
    assert not (tmp_path / "out").exists()
