"""The pipelined frame loop as users meet it: the same bytes whatever the encoder count, and
real faults (file size limit, a removed folder, signals) stop it cleanly."""
from __future__ import annotations

import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import run_cli

SMALL = ("--scene", "coursework", "--size", "160x120", "-q")


def _frames(folder: Path) -> dict[str, bytes]:
    """Every file in ``folder`` but its manifests, by name."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())
            if not p.name.startswith("manifest")}


@pytest.mark.parametrize("fmt", ["png", "exr"])
def test_one_encoder_and_many_write_the_same_bytes(tmp_path, fmt):
    runs = {}
    for encoders in ("1", "3"):
        out = tmp_path / f"enc{encoders}"
        proc = run_cli(*SMALL, "--format", fmt, "--frames", "12", "--encoders", encoders, str(out))
        assert proc.returncode == 0, proc.stderr
        runs[encoders] = _frames(out)
    assert list(runs["1"]) == [f"frame_{k:04d}.{fmt}" for k in range(12)]
    assert runs["1"] == runs["3"]
    assert len(set(runs["1"].values())) == 12  # the frames really differ


def test_bad_encoder_count_is_bad_input(tmp_path):
    proc = run_cli(*SMALL, "--encoders", "0", "out", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["monkey-render: error: encoders 0: must be at least 1"]
    assert not (tmp_path / "out").exists()


def _limit_file_size(limit: int):
    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def test_a_write_failure_mid_run_exits_1_naming_the_frame_and_leaves_no_partial_frame(tmp_path):
    args = ("--scene", "solar_system", "--size", "320x240", "--frames", "40", "-q")
    assert run_cli(*args, "ref", cwd=tmp_path).returncode == 0
    reference = _frames(tmp_path / "ref")
    sizes = [len(data) for data in reference.values()]
    # The first frame larger than every frame before it, past the first few: with the file
    # size limit at the largest earlier size, frames fail from there on, not before.
    first_too_big = next(j for j in range(3, len(sizes)) if sizes[j] > max(sizes[:j]))
    limit = max(sizes[:first_too_big])
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "monkey_render", *args, str(out)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300,
                          preexec_fn=_limit_file_size(limit))
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    m = re.fullmatch(r"monkey-render: error: (\S+/(frame_\d{4}\.png)): cannot write frame: "
                     r"File too large", lines[0])
    assert m, lines[0]
    assert sizes[int(m.group(2)[6:10])] > limit  # it names a frame that could not fit
    left = _frames(out)
    assert f"frame_{first_too_big:04d}.png" not in left
    assert all(name.startswith("frame_") for name in left), left  # no temporary files
    for name, data in left.items():  # every frame on disk is whole and right
        assert data == reference[name]
    assert len(left) >= first_too_big


def test_exr_write_failure_names_the_frame_not_its_temporary_file(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "monkey_render", *SMALL, "--format", "exr",
                           "--frames", "2", "out"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, preexec_fn=_limit_file_size(4096))
    assert proc.returncode == 1, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert re.fullmatch(r"monkey-render: error: out/frame_000[01]\.exr: cannot write frame: .+", line)
    assert ".part" not in line
    assert os.listdir(tmp_path / "out") == ["manifest.jsonl"]


def _start(tmp_path: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "monkey_render", "--frames", "3000",
                             "--size", "320x240", "-q", *args, "out"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(path: Path, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + 300
    while not path.exists():
        assert proc.poll() is None and time.monotonic() < deadline, "the run ended too early"
        time.sleep(0.01)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
@pytest.mark.parametrize("fmt", ["png", "exr"])
def test_a_signal_mid_run_exits_130_leaving_only_whole_frames(tmp_path, sig, fmt):
    from monkey_render.images import read_image

    proc = _start(tmp_path, "--format", fmt)
    _wait_for(tmp_path / "out" / f"frame_0005.{fmt}", proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == [
        "monkey-render: error: interrupted; frames already written are complete, none is half-written"]
    names = sorted(n for n in os.listdir(tmp_path / "out") if n != "manifest.jsonl")
    assert 6 <= len(names) < 3000
    assert all(re.fullmatch(rf"frame_\d{{4}}\.{fmt}", n) for n in names), names  # no .part
    for name in names:
        read_image(tmp_path / "out" / name)  # a truncated file would fail to read


def test_removing_the_output_folder_mid_run_is_a_runtime_failure(tmp_path):
    proc = _start(tmp_path)
    _wait_for(tmp_path / "out" / "frame_0003.png", proc)
    shutil.rmtree(tmp_path / "out")
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 1, err
    line, = err.strip().splitlines()
    assert re.fullmatch(r"monkey-render: error: out/frame_\d{4}\.png: cannot write frame: "
                        r"No such file or directory", line), line
