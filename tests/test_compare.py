"""monkey-render compare: verdicts, reasons, exit statuses and the reports."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from monkey_render.compare import compare_paths, profile
from monkey_render.compare.metrics import antialiased_pixels
from monkey_render.pytest_plugin import write_image_file

from conftest import GOLDEN, run_cli

STRICT = profile("strict")


def scene_like(scale: int = 1) -> np.ndarray:
    """A (96x64 times ``scale``) RGB frame, uint8: black sky, an orange disc (the Sun) and a
    red one (a planet)."""
    yy, xx = np.mgrid[0:64 * scale, 0:96 * scale] / scale
    img = np.zeros(xx.shape + (3,), np.uint8)
    img[(xx - 30) ** 2 + (yy - 32) ** 2 < 12 ** 2] = (255, 140, 25)
    img[(xx - 70) ** 2 + (yy - 20) ** 2 < 7 ** 2] = (204, 76, 76)
    return img


def save(img: np.ndarray, path: Path) -> Path:
    write_image_file(img, path)
    return path


def one(golden: np.ndarray, actual: np.ndarray, tmp_path: Path, name="f.png", thresholds=STRICT):
    """Write both images as files named ``name`` and compare them."""
    for side in ("g", "a"):
        (tmp_path / side).mkdir(exist_ok=True)
    g = save(golden, tmp_path / "g" / name)
    a = save(actual, tmp_path / "a" / name)
    (result,) = compare_paths(g, a, thresholds)
    return result


def rgba_float(img: np.ndarray) -> np.ndarray:
    return np.concatenate([img / np.float32(255), np.ones(img.shape[:2] + (1,), "f4")], axis=2)


def test_identical_images_pass(tmp_path):
    r = one(scene_like(), scene_like(), tmp_path)
    assert r.verdict == "PASS" and r.max_error == 0 and r.psnr == float("inf")
    assert r.flip_mean == 0.0


def test_small_noise_under_the_threshold_passes_with_a_warning(tmp_path):
    noise = np.random.default_rng(1).choice([-1, 0, 1], size=(64, 96, 3))
    noisy = np.clip(scene_like().astype(int) + noise, 0, 255).astype(np.uint8)
    r = one(scene_like(), noisy, tmp_path)
    assert r.verdict == "WARN", r.reasons
    assert r.max_error == pytest.approx(1 / 255, abs=1e-6)


def test_one_pixel_shift_of_an_edge_fails(tmp_path):
    shifted = np.roll(scene_like(), 1, axis=1)
    r = one(scene_like(), shifted, tmp_path)
    assert r.verdict == "FAIL"
    assert "of pixels differ by more than" in r.reasons[0]
    # The shifted edge is what a pixelmatch-style check calls anti-aliasing.
    aa = antialiased_pixels(scene_like() / np.float32(255), shifted / np.float32(255))
    assert aa[r.diff_map > STRICT.fail].mean() > 0.9


def test_changed_planet_colour_fails_with_its_location(tmp_path):
    changed = scene_like()
    yy, xx = np.mgrid[0:64, 0:96]
    changed[(xx - 70) ** 2 + (yy - 20) ** 2 < 7 ** 2] = (76, 204, 76)
    r = one(scene_like(), changed, tmp_path)
    assert r.verdict == "FAIL"
    x, y = r.max_pixel
    assert (x - 70) ** 2 + (y - 20) ** 2 < 49 and r.max_channel in ("R", "G")
    assert r.max_error == pytest.approx(128 / 255)
    assert r.flip_mean > 0


def test_size_and_channel_mismatches_fail_with_the_reason(tmp_path):
    r = one(scene_like(), scene_like()[:32], tmp_path)
    assert r.verdict == "FAIL" and r.reasons == ["size differs: golden 96x64, actual 96x32"]
    rgba = np.concatenate([scene_like(), np.full((64, 96, 1), 255, np.uint8)], axis=2)
    r = one(scene_like(), rgba, tmp_path, name="c.png")
    assert r.verdict == "FAIL" and r.reasons == ["channels differ: golden R,G,B, actual R,G,B,A"]


def test_nan_in_actual_fails_even_when_max_error_would_miss_it(tmp_path):
    golden = rgba_float(scene_like())
    actual = golden.copy()
    actual[10, 10, 0] = np.nan
    actual[11, 11, 1] = np.inf
    loose = STRICT.with_overrides(fail=10.0, fail_percent=100.0)
    r = one(golden, actual, tmp_path, name="f.exr", thresholds=loose)
    assert r.verdict == "FAIL"
    assert r.reasons == ["2 NaN/Inf values where the golden has finite ones"]
    assert r.max_error == 0.0  # the finite pixels all agree


def test_exr_depth_channel_is_compared(tmp_path):
    golden = np.concatenate([rgba_float(scene_like()), np.full((64, 96, 1), 10.0, "f4")], axis=2)
    deeper = golden.copy()
    deeper[..., 4] = 11.0  # every pixel 10% further away
    r = one(golden, deeper, tmp_path, name="z.exr")
    assert r.channels == ("R", "G", "B", "A", "Z")
    assert r.verdict == "FAIL" and r.max_channel == "Z"
    assert r.max_error == pytest.approx(0.1, rel=1e-3)  # relative depth error


def _folder(tmp_path: Path, name: str, frames: dict[str, np.ndarray]) -> Path:
    folder = tmp_path / name
    folder.mkdir()
    for fname, img in frames.items():
        save(img, folder / fname)
    return folder


def test_cli_folders_report_missing_frames_and_write_reports(tmp_path):
    base = scene_like()
    changed = base.copy()
    changed[:8, :8] = 255
    golden = _folder(tmp_path, "golden", {"frame_0000.png": base, "frame_0001.png": base,
                                          "frame_0002.png": base})
    actual = _folder(tmp_path, "actual", {"frame_0000.png": base, "frame_0001.png": changed,
                                          "frame_0003.png": base})
    proc = run_cli("compare", str(golden), str(actual), "--out", str(tmp_path / "report"))
    assert proc.returncode == 1, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 4
    assert lines[0].startswith("frame_0000.png  PASS")
    assert lines[1].startswith("frame_0001.png  FAIL")
    assert lines[2] == "frame_0002.png  FAIL  missing on the actual side"
    assert lines[3] == "frame_0003.png  FAIL  missing on the golden side"
    report = tmp_path / "report"
    page = (report / "report.html").read_text()
    for name in ("frame_0000.png", "frame_0001.png", "frame_0002.png", "frame_0003.png"):
        assert name in page
    assert page.index("frame_0001.png") < page.index("frame_0000.png")  # failures first
    for kind in ("golden", "actual", "diff", "flip", "overlay"):
        assert (report / f"frame_0001.{kind}.png").is_file()
        assert f'src="frame_0001.{kind}.png"' in page
    assert "http://" not in page and "https://" not in page  # no external assets
    data = json.loads((report / "report.json").read_text())
    assert data["failed"] == 3 and data["total"] == 4
    pair = {p["name"]: p for p in data["pairs"]}["frame_0001.png"]
    assert pair["max_error"] == 1.0 and pair["verdict"] == "FAIL"
    junit = ET.parse(report / "junit.xml").getroot()
    assert junit.get("tests") == "4" and junit.get("failures") == "3"
    assert len(junit.findall("testcase/failure")) == 3


def test_cli_passes_a_fresh_default_run_against_the_golden_folder(tmp_path):
    proc = run_cli("--scene", "solar_system", "-q", "out", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    proc = run_cli("compare", str(GOLDEN / "solar_system"), "out", "--out", "report", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 120 and all("  PASS  " in line for line in lines)
    assert (tmp_path / "report" / "report.html").is_file()
    assert not list((tmp_path / "report").glob("*.diff.png"))  # only failures get images


def test_cli_bad_input_exits_2_with_one_line(tmp_path):
    good = save(scene_like(), tmp_path / "good.png")
    (tmp_path / "broken.png").write_bytes(b"\x89PNG\r\n\x1a\n not really")
    (tmp_path / "folder").mkdir()
    cases = [
        (["compare", str(good), str(tmp_path / "broken.png")], "broken.png"),
        (["compare", str(good), str(tmp_path / "nope.png")], "nope.png: actual path not found"),
        (["compare", str(good), str(tmp_path / "folder")], "two image files or two folders"),
        (["compare", str(good), str(good), "--fail", "-1"], "--fail -1"),
        (["compare", str(good), str(good), "--profile", "loose"], "loose"),
    ]
    for args, words in cases:
        proc = run_cli(*args)
        assert proc.returncode == 2, (args, proc.stderr)
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0] and "Traceback" not in proc.stderr, lines


def test_cross_driver_profile_tolerates_speckles_that_strict_fails(tmp_path):
    golden = scene_like(scale=4)  # 384x256
    speckled = golden.copy()
    rng = np.random.default_rng(3)
    ys, xs = rng.integers(0, 256, 200), rng.integers(0, 384, 200)
    speckled[ys, xs] = (255, 150, 25)  # scattered single pixels, like llvmpipe's sun speckles
    assert one(golden, speckled, tmp_path, thresholds=STRICT).verdict == "FAIL"
    assert one(golden, speckled, tmp_path, name="x.png", thresholds=profile("cross-driver")).verdict != "FAIL"
