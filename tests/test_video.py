"""Video output with real encoders (PyAV's libx264, libvpx-vp9, ProRes, GIF), decoded back."""
from __future__ import annotations

import os
import signal
import subprocess
import time

import numpy as np
import pytest
from PIL import Image

from conftest import run_cli, start_cli

REF = ("--scene", "solar_system", "--size", "320x240")
MIN_PSNR = 30.0  # dB against the PNG frames: 4:2:0 chroma and the planets' speckles cost most


def decode(path, alpha: bool = False):
    """(frames as (h, w, 3|4) uint8, width, height, frames/s, codec) of a video, by PyAV."""
    import av

    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        frames = [f.to_ndarray(format="rgba" if alpha else "rgb24")
                  for f in container.decode(video=0)]
        return frames, stream.width, stream.height, float(stream.average_rate), stream.codec_context.name


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = np.mean((a.astype(float) - b.astype(float)) ** 2)
    return float("inf") if mse == 0 else 10 * np.log10(255 ** 2 / mse)


@pytest.fixture(scope="module")
def pngs(tmp_path_factory):
    out = tmp_path_factory.mktemp("png") / "out"
    assert run_cli(*REF, "--frames", "24", "-q", str(out)).returncode == 0
    return [np.asarray(Image.open(out / f"frame_{k:04d}.png")) for k in range(24)]


@pytest.mark.parametrize("name, codec", [("solar.mp4", "h264"), ("solar.webm", "vp9")])
def test_mp4_and_webm_decode_to_the_frames(tmp_path, pngs, name, codec):
    out = tmp_path / name
    proc = run_cli(*REF, "--frames", "24", "--fps", "24", str(out))
    assert proc.returncode == 0, proc.stderr
    frames, w, h, fps, decoded_codec = decode(out)
    assert (len(frames), w, h, fps, decoded_codec) == (24, 320, 240, 24.0, codec)
    for k in (0, 11, 23):
        assert psnr(frames[k], pngs[k]) > MIN_PSNR
    assert psnr(frames[3], pngs[11]) < psnr(frames[11], pngs[11])  # the right frame, in order
    assert sorted(os.listdir(tmp_path)) == [name, f"{name}.manifest.jsonl"]


def test_fps_comes_from_the_scene(tmp_path):
    proc = run_cli(*REF, "--frames", "3", "--set", "timeline.fps=12.5", "-q", str(tmp_path / "a.mp4"))
    assert proc.returncode == 0, proc.stderr
    assert decode(tmp_path / "a.mp4")[3] == 12.5


def test_mov_with_alpha_keeps_it(tmp_path):
    out = tmp_path / "a.mov"
    proc = run_cli(*REF, "--frames", "2", "--alpha", "-q", str(out))
    assert proc.returncode == 0, proc.stderr
    frames, *_rest, codec = decode(out, alpha=True)
    assert codec == "prores" and frames[0].shape[2] == 4
    alpha = frames[0][..., 3]
    assert alpha.min() < 10 and alpha.max() > 245  # transparent background, opaque Sun
    assert ((alpha > 80) & (alpha < 125)).sum() > 50  # the planets' 0.4


def test_alpha_where_the_codec_has_none_is_refused(tmp_path):
    proc = run_cli(*REF, "--frames", "2", "--alpha", "-q", str(tmp_path / "a.mp4"))
    assert proc.returncode == 2
    line, = proc.stderr.strip().splitlines()
    assert "keeps no alpha channel" in line and "mov" in line
    assert not (tmp_path / "a.mp4").exists()


def test_gif_preview(tmp_path, pngs):
    out = tmp_path / "p.gif"
    assert run_cli(*REF, "--frames", "4", "-q", str(out)).returncode == 0
    with Image.open(out) as img:
        assert img.format == "GIF" and img.n_frames == 4 and img.size == (320, 240)
        assert psnr(np.asarray(img.convert("RGB")), pngs[0]) > 25


def test_odd_sizes_are_padded_to_even(tmp_path):
    out = tmp_path / "odd.mp4"
    assert run_cli("--scene", "solar_system", "--size", "161x121", "--frames", "2", "-q",
                   str(out)).returncode == 0
    frames, w, h, *_ = decode(out)
    assert (w, h) == (162, 122) and len(frames) == 2


def test_an_interrupted_video_leaves_nothing_at_the_final_name(tmp_path):
    out = tmp_path / "long.mp4"
    proc = start_cli(*REF, "--frames", "5000", "-q", str(out), stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".long.mp4.*.part")):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.01)
    time.sleep(0.3)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert os.listdir(tmp_path) == []


def test_a_finished_video_is_kept_and_another_job_refused(tmp_path):
    out = tmp_path / "v.mp4"
    assert run_cli(*REF, "--frames", "3", "-q", str(out)).returncode == 0
    before = out.read_bytes()
    again = run_cli(*REF, "--frames", "3", str(out))
    assert again.returncode == 0 and "already done" in again.stderr
    other = run_cli(*REF, "--frames", "4", "--crf", "30", "-q", str(out))
    assert other.returncode == 2 and "not this job's video" in other.stderr
    assert out.read_bytes() == before


@pytest.mark.parametrize("args, words", [
    (["--format", "mp4", "out"], "writes one video file"),
    (["--fps", "10", "out"], "are for video formats"),
    (["--codec", "libvpx-vp9", "o.mp4"], "does not go in mp4"),
    (["--preset", "fast", "o.webm"], "--preset applies to libx264"),
    (["--jobs", "2", "o.mp4"], "render its frames with them"),
    (["--crf", "99", "o.mp4"], "crf 99"),
])
def test_bad_video_options_are_one_line(tmp_path, args, words):
    proc = run_cli(*REF, "--frames", "2", "-q", *args, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert words in line
    assert os.listdir(tmp_path) == []


def test_video_assembles_a_verified_frame_folder_and_refuses_a_gap(tmp_path, pngs):
    frames = tmp_path / "frames"
    for i in range(2):  # two shards fill the folder
        assert run_cli(*REF, "--frames", "24", "--shard", f"{i}/2", "-q", str(frames)).returncode == 0
    proc = run_cli("video", str(frames), str(tmp_path / "all.webm"), "-q")
    assert proc.returncode == 0, proc.stderr
    decoded, w, h, fps, _ = decode(tmp_path / "all.webm")
    assert (len(decoded), w, h, fps) == (24, 320, 240, 30.0)
    assert psnr(decoded[20], pngs[20]) > MIN_PSNR
    (frames / "frame_0013.png").unlink()
    proc = run_cli("video", str(frames), str(tmp_path / "gap.mp4"))
    assert proc.returncode == 2
    line, = proc.stderr.strip().splitlines()
    assert "frame_0013.png (missing)" in line
    assert not (tmp_path / "gap.mp4").exists()


def test_set_values_land_in_the_frames(tmp_path):
    base = ("--scene", "solar_system", "--size", "256x192", "--range", "0", "--alpha", "-q")
    runs = {}
    for planets in (3, 5):
        out = tmp_path / f"p{planets}"
        proc = run_cli(*base, "--set", f"objects.0.solar_system.planets={planets}",
                       "--set", "objects.0.solar_system.orbit_radius=1.0", str(out))
        assert proc.returncode == 0, proc.stderr
        alpha = np.asarray(Image.open(out / "frame_0000.png"))[..., 3]
        runs[planets] = np.count_nonzero(alpha == 102)  # planets write alpha 0.4
    assert runs[5] > runs[3] * 1.4  # five planets show, not three


@pytest.mark.parametrize("setting, words", [
    ("objects.0.solar_system.planets=-1", "objects[0].solar_system.planets: expected int >= 0"),
    ("camera.fovy=3", "camera: unknown key 'fovy'"),
    ("objects.5.effect=explode", "the scene has 1 object"),
    ("objects.sun.effect=explode", "no object is named 'sun'"),
    ("output.background=[0,0]", "output.background: expected 3 finite numbers, got 2"),
    ("nonsense", "expected KEY=VALUE"),
    ("camera.fov_y_deg.x=1", "camera.fov_y_deg is a value"),
])
def test_bad_set_values_give_the_schema_key_path(tmp_path, setting, words):
    proc = run_cli("--scene", "solar_system", "--set", setting, "-q", "out", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert words in line
    assert not (tmp_path / "out").exists()


def test_contact_sheet_shows_every_nth_frame_labelled(tmp_path):
    frames = tmp_path / "f"
    assert run_cli("--scene", "solar_system", "--size", "160x120", "--frames", "30", "-q",
                   str(frames)).returncode == 0
    sheet = tmp_path / "sheet.png"
    proc = run_cli("contact-sheet", str(frames), str(sheet), "--every", "5", "--columns", "3",
                   "--width", "80")
    assert proc.returncode == 0, proc.stderr
    assert "6 frames" in proc.stderr
    img = np.asarray(Image.open(sheet).convert("RGB")).astype(int)
    assert img.shape == (2 * (60 + 18), 3 * 80, 3)  # 6 thumbnails, 3 columns, labels below
    first = np.asarray(Image.open(frames / "frame_0000.png").resize((80, 60), Image.Resampling.BOX))
    later = np.asarray(Image.open(frames / "frame_0025.png").resize((80, 60), Image.Resampling.BOX))
    assert np.abs(img[0:60, 0:80] - first).max() <= 1
    assert np.abs(img[78:138, 160:240] - later).max() <= 1   # frame 25: row 2, column 3
    label = img[60:78, 0:80]
    assert (label > 200).any()  # the frame number is written under each frame
    bad = run_cli("contact-sheet", str(tmp_path / "nothing"), str(sheet))
    assert bad.returncode == 2 and "not a folder of frames" in bad.stderr
