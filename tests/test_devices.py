"""Choosing which GPU renders: EGL device listing, --device, --require-gpu. On this machine
EGL has one device, Mesa's software device (llvmpipe), so what is tested is everything that
can be on it; the choice among several devices is tested on the pure function that makes it."""
from __future__ import annotations

import pytest

from conftest import run_cli
from monkey_render.egl_devices import EGLDevice, choose_device, list_devices, parse_device
from monkey_render.errors import ConfigError, ContextError
from monkey_render.gl_context import create_context, is_software_renderer

GPU = EGLDevice(0, ("EGL_NV_device_cuda", "EGL_EXT_device_drm"), "/dev/dri/card1", 1)
SOFTWARE = EGLDevice(1, ("EGL_MESA_device_software",), None, None)
GPU2 = EGLDevice(2, ("EGL_EXT_device_drm",), "/dev/dri/card2", None)


def test_egl_lists_the_software_device_here():
    devices = list_devices()
    assert [d.index for d in devices] == list(range(len(devices)))
    assert any(d.software for d in devices)


@pytest.mark.parametrize("choice, devices, expected", [
    ("auto", [SOFTWARE, GPU], 0),        # the first GPU wins over llvmpipe, wherever it is
    ("auto", [GPU2, SOFTWARE], 2),
    ("auto", [SOFTWARE], 1),              # no GPU: llvmpipe
    ("cpu", [GPU, SOFTWARE, GPU2], 1),
    (2, [GPU, SOFTWARE, GPU2], 2),
])
def test_choose_device(choice, devices, expected):
    assert choose_device(choice, devices) == expected


def test_choose_device_refuses_what_is_not_there():
    with pytest.raises(ConfigError, match=r"device 3: this machine has 2 EGL devices \(0, 1\)"):
        choose_device(3, [GPU, SOFTWARE])
    with pytest.raises(ConfigError, match="device cpu: EGL lists no software device"):
        choose_device("cpu", [GPU])


@pytest.mark.parametrize("text, expected", [("auto", "auto"), (" CPU ", "cpu"), ("0", 0),
                                            ("12", 12), (None, "auto")])
def test_parse_device(text, expected):
    assert parse_device(text) == expected


@pytest.mark.parametrize("text", ["gpu", "-1", "1.5", ""])
def test_parse_device_refuses_other_words(text):
    with pytest.raises(ConfigError, match="device"):
        parse_device(text)


@pytest.mark.parametrize("renderer, software", [
    ("llvmpipe (LLVM 15.0.6, 256 bits)", True), ("softpipe", True),
    ("Software Rasterizer", True), ("NVIDIA H100 80GB HBM3/PCIe/SSE2", False),
    ("AMD Radeon RX 7900 XTX (radeonsi, navi31, LLVM 15.0.7, DRM 3.54)", False)])
def test_software_renderers_are_recognised(renderer, software):
    assert is_software_renderer(renderer) is software


def test_a_context_on_device_0_and_on_cpu_is_llvmpipe_here():
    for device in (0, "cpu"):
        with create_context("egl", device) as gl:
            assert gl.device == 0 and gl.is_software()


def test_require_gpu_refuses_llvmpipe():
    with pytest.raises(ContextError, match="llvmpipe.*which renders on the CPU; --require-gpu"):
        create_context("egl", require_gpu=True)


def test_info_devices_lists_index_kind_and_renderer():
    proc = run_cli("info", "--devices")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == len(list_devices())
    software = [line for line in lines if line.split(":")[1].strip().startswith("cpu")]
    assert software and "renderer: llvmpipe" in software[0] and "cuda: -" in software[0]
    assert lines[0].startswith("0: ")


@pytest.mark.parametrize("args, env, status, words", [
    (["--device", "9"], {}, 2, ["device 9", "info --devices"]),
    ([], {"MONKEY_RENDER_DEVICE": "9"}, 2, ["device 9"]),
    (["--device", "gpu"], {}, 2, ["device 'gpu'"]),
    (["--backend", "osmesa", "--device", "0"], {}, 2, ["device 0", "EGL"]),
    (["--require-gpu"], {}, 3, ["llvmpipe", "--require-gpu needs a GPU"]),  # retry elsewhere
])
def test_device_errors_on_the_command_line(tmp_path, args, env, status, words):
    proc = run_cli(*args, "--frames", "1", "-q", "out", cwd=tmp_path, env=env)
    assert proc.returncode == status, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert line.startswith("monkey-render: error: ") and "Traceback" not in proc.stderr
    for word in words:
        assert word in line
    assert not (tmp_path / "out").exists()


def test_device_choice_renders_the_same_frame_and_verbose_names_the_renderer(tmp_path):
    outs = []
    for i, args in enumerate((["--device", "0"], ["--device", "cpu"], ["--device", "auto"])):
        proc = run_cli("--scene", "solar_system", "--size", "64x48", "--frames", "1", "-v",
                       *args, f"o{i}", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        assert proc.stderr.splitlines()[0].startswith("monkey-render: renderer: llvmpipe")
        assert "egl device 0" in proc.stderr.splitlines()[0]
        outs.append((tmp_path / f"o{i}" / "frame_0000.png").read_bytes())
    assert outs[0] == outs[1] == outs[2]
