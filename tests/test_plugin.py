"""The pytest plugin's golden flow, run in a temporary project through pytester."""
from __future__ import annotations

import OpenImageIO  # noqa: F401 - imported here, outside the runs below, on purpose
import pytest

# pytester's in-process runs drop the modules they imported when they end; a pybind11 module
# such as OpenImageIO imported afresh by the next run aborts the process. Imported once above,
# it outlives every run.
pytest_plugins = ["pytester"]

TEST_FILE = """
import numpy as np

def frame(value):
    img = np.zeros((24, 32, 3), "f4")
    img[6:18, 8:24] = value
    return img

def test_frame(golden_frame):
    golden_frame(frame({value}), "scene/frame_0000.png")
"""


@pytest.fixture
def project(pytester, monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    pytester.makeini("[pytest]\n")
    return pytester


def test_missing_golden_is_a_failure_not_a_pass(project):
    project.makepyfile(test_x=TEST_FILE.format(value=0.5))
    result = project.runpytest()
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*golden frame *scene/frame_0000.png is missing*--update-golden*"])
    assert not (project.path / "golden").exists()


def test_update_golden_writes_then_compares_then_reports_changes(project):
    project.makepyfile(test_x=TEST_FILE.format(value=0.5))
    result = project.runpytest("--update-golden")
    result.assert_outcomes(passed=1)
    golden = project.path / "golden" / "scene" / "frame_0000.png"
    assert golden.is_file()
    result.stdout.fnmatch_lines(["*1 golden frame(s) written*"])

    result = project.runpytest()
    result.assert_outcomes(passed=1)

    project.makepyfile(test_x=TEST_FILE.format(value=0.9))
    result = project.runpytest()
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*scene/frame_0000.png differs from its golden*FAIL*max 0.40*",
                                 "*images and report: *golden-results*report.html*"])
    results = list((project.path / "golden-results").glob("*/"))
    assert len(results) == 1
    for name in ("report.html", "report.json", "junit.xml", "scene_frame_0000.png.diff.png",
                 "scene_frame_0000.png.overlay.png", "frame_0000.result.png"):
        assert (results[0] / name).is_file(), name

    before = golden.read_bytes()
    result = project.runpytest("--update-golden")
    result.assert_outcomes(passed=1)
    assert golden.read_bytes() != before
    assert project.runpytest().ret == 0


def test_update_golden_refuses_to_run_in_ci(project, monkeypatch):
    project.makepyfile(test_x=TEST_FILE.format(value=0.5))
    monkeypatch.setenv("CI", "true")
    result = project.runpytest("--update-golden")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["*--update-golden refuses to run when CI is set*"])
    assert not (project.path / "golden").exists()


def test_a_failure_says_when_the_goldens_come_from_another_driver(project):
    project.makepyfile(test_x=TEST_FILE.format(value=0.5))
    project.runpytest("--update-golden").assert_outcomes(passed=1)
    (project.path / "golden" / "scene" / "golden.json").write_text('{"renderer": "llvmpipe (LLVM 15)"}')
    project.makepyfile(test_x=TEST_FILE.format(value=0.9).replace(
        '"scene/frame_0000.png")', '"scene/frame_0000.png", renderer="NVIDIA H100")'))
    result = project.runpytest()
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*note: the goldens were made by llvmpipe (LLVM 15), the actual "
                                 "frames by NVIDIA H100*--profile cross-driver*"])
