"""``monkey-render bench`` reports every stage and both throughputs, and leaves nothing behind.
(What it measures is not asserted: timings are for the README, never for a test's verdict.)"""
from __future__ import annotations

import json

import pytest

from conftest import run_cli

STAGES = ("draw_ms", "readback_ms", "convert_ms", "encode_ms", "write_ms")


@pytest.mark.parametrize("fmt", ["png", "exr"])
def test_bench_json_reports_stages_throughputs_and_environment(tmp_path, fmt):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    proc = run_cli("bench", "--frames", "6", "--warmup", "1", "--size", "64x48", "--format", fmt,
                   "--encoders", "2", "--json", env={"TMPDIR": str(tmp)})
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert result["scene"] == "solar_system" and result["size"] == [64, 48]
    assert result["format"] == fmt and result["frames"] == 6 and result["encoders"] == 2
    assert result["compression"] == ("fpng" if fmt == "png" else "zip")
    for stage in STAGES:
        assert result[stage] >= 0.0
    assert result["draw_ms"] > 0 and result["readback_ms"] > 0 and result["bytes_per_frame"] > 0
    assert result["render_only_fps"] > 0 and result["end_to_end_fps"] > 0
    assert result["ratio"] == pytest.approx(result["end_to_end_fps"] / result["render_only_fps"],
                                            abs=1e-3)
    env = result["environment"]
    assert "llvmpipe" in env["renderer"] and env["backend"] == "egl" and env["cpus"] >= 1
    assert env["packages"]["moderngl"] and env["packages"]["monkey-render"]
    assert list(tmp.iterdir()) == []  # its temporary folder is removed


def test_bench_prints_a_readable_report(tmp_path):
    proc = run_cli("bench", "--frames", "3", "--warmup", "0", "--size", "32x24",
                   "--png-compression", "small", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    for word in ("draw", "read back", "convert", "encode", "write", "render-only", "end-to-end",
                 "ratio", "llvmpipe", "png (9)"):
        assert word in proc.stdout
    assert list(tmp_path.iterdir()) == []


def test_bench_bad_input_is_one_line(tmp_path):
    proc = run_cli("bench", "--frames", "0", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["monkey-render: error: frames 0: must be at least 1"]


def test_bench_measures_video_encoding_too(tmp_path):
    proc = run_cli("bench", "--format", "mp4", "--preset", "ultrafast", "--frames", "5",
                   "--warmup", "1", "--size", "64x48", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert result["format"] == "mp4" and result["encoders"] == 1
    assert result["compression"] == "libx264 yuv420p crf 18 ultrafast"
    assert result["encode_ms"] > 0 and result["end_to_end_fps"] > 0 and result["bytes_per_frame"] > 0
    assert list(tmp_path.iterdir()) == []
