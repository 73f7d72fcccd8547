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
    path.parent.mkdir(parents=True, exist_ok=True)
    write_image_file(img, path)
    return path


def one(golden: np.ndarray, actual: np.ndarray, tmp_path: Path, name="f.png", thresholds=STRICT):
    """Write both images as files named ``name`` and compare them."""
    for side in ("g", "a"):
        (tmp_path / side).mkdir(exist_ok=True)
    g = save(golden, tmp_path / "g" / name)
    a = save(actual, tmp_path / "a" / name)
    (result,) = compare_paths(g, a, thresholds, flip=True)
    return result


def rgba_float(img: np.ndarray) -> np.ndarray:
    return np.concatenate([img / np.float32(255), np.ones(img.shape[:2] + (1,), "f4")], axis=2)


def test_identical_images_pass(tmp_path):
    r = one(scene_like(), scene_like(), tmp_path)
    assert r.verdict == "PASS" and r.max_error == 0 and r.psnr == float("inf")
    assert r.flip_mean == 0.0


def test_strict_warns_on_a_few_stray_pixels_and_fails_any_clear_local_change(tmp_path):
    base = np.full((256, 256, 3), 40, np.uint8)
    few = base.copy()
    few[[3, 90, 200], [7, 100, 30]] += 1  # 3 of 65536 pixels one level off
    r = one(base, few, tmp_path, name="few.png")
    assert r.verdict == "WARN", r.reasons
    assert r.max_error == pytest.approx(1 / 255, abs=1e-6)
    planet = base.copy()
    yy, xx = np.mgrid[0:256, 0:256]
    planet[(xx - 128) ** 2 + (yy - 128) ** 2 < 20 ** 2] += 1  # a whole planet one level off
    assert one(base, planet, tmp_path, name="planet.png").verdict == "FAIL"
    block = base.copy()
    block[:20, :35] = 255  # a 700-pixel block turned white: 1% of the picture
    r = one(base, block, tmp_path, name="block.png", thresholds=STRICT.with_overrides(fail_percent=5))
    assert r.verdict == "FAIL" and any("hard-fail" in reason for reason in r.reasons)
    hard_warn = STRICT.with_overrides(fail_percent=100, hard_fail=1.0, hard_warn=0.5)
    r = one(base, block, tmp_path, name="hw.png", thresholds=hard_warn)
    assert r.verdict == "WARN" and any("hard-warn" in reason for reason in r.reasons)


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
    assert r.reasons[0] == "2 values are NaN or infinite on one side only, or differently on the two"
    assert r.max_error == float("inf")  # a non-finite difference is infinitely large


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
        assert (report / f"frame_0001.png.{kind}.png").is_file()
        assert f'src="frame_0001.png.{kind}.png"' in page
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


@pytest.mark.parametrize("g, a, verdict", [
    (np.nan, 0.5, "FAIL"),        # NaN in the golden only
    (np.inf, -np.inf, "FAIL"),    # infinities of opposite sign
    (np.nan, np.nan, "PASS"),     # the same NaN on both sides
    (np.inf, np.inf, "PASS"),
])
def test_non_finite_values_are_counted_on_both_sides(tmp_path, g, a, verdict):
    golden = rgba_float(scene_like())
    actual = golden.copy()
    golden[5, 5, 0], actual[5, 5, 0] = g, a
    r = one(golden, actual, tmp_path, name="n.exr")
    assert r.verdict == verdict, r.reasons
    if verdict == "FAIL":
        assert r.max_error == float("inf") and "hard-fail" in r.reasons[-1]


def test_colour_under_alpha_is_compared_as_stored(tmp_path):
    golden = np.zeros((16, 16, 4), np.uint8)
    golden[..., :3] = 120
    golden[:8, :, 3] = 255      # top half opaque, bottom half fully transparent
    actual = golden.copy()
    actual[8:, :, :3] = 10      # colour changed where alpha is 0: premultiplying hides it
    r = one(golden, actual, tmp_path, name="a.png")
    assert r.verdict == "FAIL" and r.max_error == pytest.approx(110 / 255)
    half = golden.copy()
    half[:, :, 3] = 102
    changed = half.copy()
    changed[..., 0] = 119       # one level of colour under alpha 0.4 still counts in full
    assert one(half, changed, tmp_path, name="b.png").max_error == pytest.approx(1 / 255)


def test_flip_is_computed_only_when_a_limit_or_a_report_needs_it(tmp_path):
    changed = scene_like()
    changed[:10] = 255
    g, a = save(scene_like(), tmp_path / "g" / "x.png"), save(changed, tmp_path / "a" / "x.png")
    assert compare_paths(g, a, STRICT)[0].flip_mean is None
    assert compare_paths(g, a, profile("cross-driver"))[0].flip_mean > 0  # it has a FLIP limit
    proc = run_cli("compare", str(g), str(a), "--flip-max", "1")
    assert "flip 0.0" in proc.stdout or "flip 0." in proc.stdout


def test_an_unreadable_frame_in_a_folder_fails_its_pair_and_the_rest_is_compared(tmp_path):
    base = scene_like()
    golden = _folder(tmp_path, "golden", {"frame_0000.png": base, "frame_0001.png": base})
    actual = _folder(tmp_path, "actual", {"frame_0000.png": base, "frame_0001.png": base})
    data = (actual / "frame_0001.png").read_bytes()
    (actual / "frame_0001.png").write_bytes(data[: len(data) // 2])  # truncated
    proc = run_cli("compare", str(golden), str(actual), "--out", str(tmp_path / "report"))
    assert proc.returncode == 1, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert lines[0].startswith("frame_0000.png  PASS")
    assert lines[1].startswith("frame_0001.png  FAIL") and "cannot read image" in lines[1]
    assert (tmp_path / "report" / "report.html").is_file()
    single = run_cli("compare", str(golden / "frame_0001.png"), str(actual / "frame_0001.png"))
    assert single.returncode == 2  # one pair named on the command line is bad input


def test_reports_escape_names_encode_links_and_keep_artifacts_apart(tmp_path):
    base = scene_like()
    changed = base.copy()
    changed[:8] = 255
    odd = "a&b <i>#1?%20 \x01.png"
    golden = _folder(tmp_path, "golden", {odd: base, "same.png": base})
    actual = _folder(tmp_path, "actual", {odd: changed, "same.png": changed})
    rgba = rgba_float(base)
    write_image_file(rgba, golden / "same.exr")
    bright = rgba.copy()
    bright[:8] = 2.0
    write_image_file(bright, actual / "same.exr")
    report = tmp_path / "report"
    proc = run_cli("compare", str(golden), str(actual), "--out", str(report))
    assert proc.returncode == 1
    page = (report / "report.html").read_text()
    assert "<i>" not in page and "a&amp;b &lt;i&gt;#1?%20" in page
    assert 'src="a%26b%20%3Ci%3E%231%3F%2520%20%01.png.diff.png"' in page
    assert (report / "same.png.diff.png").is_file() and (report / "same.exr.diff.png").is_file()
    root = ET.parse(report / "junit.xml").getroot()  # valid XML despite the control character
    assert len(root.findall("testcase")) == 3


def test_out_inside_a_compared_folder_is_refused(tmp_path):
    golden = _folder(tmp_path, "golden", {"f.png": scene_like()})
    actual = _folder(tmp_path, "actual", {"f.png": scene_like()})
    proc = run_cli("compare", str(golden), str(actual), "--out", str(actual / "report"))
    assert proc.returncode == 2
    assert "inside" in proc.stderr and not (actual / "report").exists()


def test_compare_prints_no_runtime_warnings(tmp_path):
    golden = rgba_float(scene_like())
    actual = golden.copy()
    golden[1, 1, 0], actual[1, 1, 0] = np.inf, np.inf
    golden[2, 2, 1], actual[2, 2, 1] = np.inf, -np.inf
    g, a = save(golden, tmp_path / "g.exr"), save(actual, tmp_path / "a.exr")
    proc = run_cli("compare", str(g), str(a))
    assert proc.returncode == 1
    assert "Warning" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_compare_says_when_the_frames_come_from_another_driver(tmp_path):
    import json
    import shutil

    actual = tmp_path / "actual"
    assert run_cli("--scene", "solar_system", "--frames", "2", "-q", str(actual)).returncode == 0
    golden = tmp_path / "golden"
    golden.mkdir()
    for name in ("frame_0000.png", "frame_0001.png"):
        shutil.copy(actual / name, golden / name)
    meta = json.loads((GOLDEN / "solar_system" / "golden.json").read_text())
    assert "llvmpipe" in meta["renderer"] and meta["vendor"] and meta["version"]
    (golden / "golden.json").write_text(json.dumps({**meta, "renderer": "NVIDIA H100/PCIe/SSE2"}))
    proc = run_cli("compare", str(golden), str(actual))
    assert proc.returncode == 0
    assert "note: the goldens were made by NVIDIA H100/PCIe/SSE2, the actual frames by llvmpipe" in proc.stderr
    assert "--profile cross-driver" in proc.stderr
    (golden / "golden.json").write_text(json.dumps(meta))
    assert "note:" not in run_cli("compare", str(golden), str(actual)).stderr
