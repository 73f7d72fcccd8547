"""pytest plugin for golden-frame tests, registered through the ``pytest11`` entry point.

    def test_frame(golden_frame):
        golden_frame(rgba, "solar_system/frame_0000.png")

compares ``rgba`` ((h, w, 3|4) float in [0, 1] or uint8, or an image path) with
``<rootdir>/golden/solar_system/frame_0000.png`` using the same code as ``monkey-render
compare``. On failure the diff images and reports go under ``golden-results/<test>/``.
``pytest --update-golden`` writes missing or changed goldens; it refuses to run when ``CI`` is
set, and without it a missing golden is a failure.
"""
from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

import numpy as np
import pytest

_UPDATED = pytest.StashKey[list]()


def pytest_addoption(parser):
    group = parser.getgroup("monkey-render", "golden frames (monkey-render)")
    group.addoption("--update-golden", action="store_true", default=False,
                    help="write missing or changed golden frames instead of failing (never in CI)")
    group.addoption("--golden-results", default=None, metavar="DIR",
                    help="where failing comparisons write their images and reports "
                         "(default: the golden_results ini value)")
    parser.addini("golden_dir", "folder of golden frames, relative to the rootdir", default="golden")
    parser.addini("golden_results", "folder for failure artifacts, relative to the rootdir",
                  default="golden-results")
    parser.addini("golden_profile", "compare profile: strict or cross-driver", default="strict")


def pytest_configure(config):
    config.stash[_UPDATED] = []
    if config.getoption("--update-golden") and os.environ.get("CI"):
        raise pytest.UsageError("--update-golden refuses to run when CI is set: goldens are "
                                "reviewed and updated by a person, never by a CI run")


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    updated = config.stash.get(_UPDATED, [])
    if updated:
        terminalreporter.write_sep("-", f"monkey-render: {len(updated)} golden frame(s) written")
        for path in updated:
            terminalreporter.write_line(f"  {path}")


def _as_rgba(image: np.ndarray) -> np.ndarray:
    """(h, w, 3|4) uint8 or float -> (h, w, 4) float32 (alpha 1 added for RGB)."""
    data = np.asarray(image)
    if data.ndim != 3 or data.shape[2] not in (3, 4, 5):
        raise ValueError(f"golden_frame takes (h, w, 3|4|5) images, got shape {data.shape}")
    data = data.astype("f4") / 255.0 if data.dtype == np.uint8 else data.astype("f4")
    if data.shape[2] == 3:
        data = np.concatenate([data, np.ones(data.shape[:2] + (1,), "f4")], axis=2)
    return data


def write_image_file(image: np.ndarray, path: Path) -> None:
    """``image`` written as the golden would be: PNG (RGB for 3 channels, RGBA for 4) or EXR
    (RGBA, plus Z when a fifth channel is given)."""
    from monkey_render.writers import write_image

    rgba = _as_rgba(image)
    if path.suffix.lower() == ".exr":
        write_image(path, rgba[:, :, :4], rgba[:, :, 4] if rgba.shape[2] == 5 else None)
    else:
        write_image(path, rgba[:, :, :np.asarray(image).shape[2]])


class GoldenFrame:
    """The ``golden_frame`` fixture's value: call it with an image and a golden name."""

    def __init__(self, request):
        config = request.config
        root = Path(config.rootpath)
        self._golden_dir = root / config.getini("golden_dir")
        results = config.getoption("--golden-results") or config.getini("golden_results")
        safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", request.node.nodeid).strip("_")
        self._results = (root / results) / safe
        self._update = config.getoption("--update-golden")
        self._profile = config.getini("golden_profile")
        self._updated = config.stash[_UPDATED]

    def __call__(self, image, name: str, profile: str | None = None,
                 renderer: str | None = None, **thresholds):
        """Compare ``image`` (array or path) with golden ``name``; returns the PairResult.
        ``renderer``: the GL renderer that made ``image``; a failure then says when the
        goldens' golden.json names another one."""
        from monkey_render.compare import profile as get_profile
        from monkey_render.compare.pairs import compare_pair
        from monkey_render.compare.report import write_reports

        golden = self._golden_dir / name
        limits = get_profile(profile or self._profile).with_overrides(**thresholds)
        with tempfile.TemporaryDirectory() as tmp:
            if isinstance(image, (str, os.PathLike)):
                actual = Path(image)
            else:
                actual = Path(tmp) / golden.name
                write_image_file(image, actual)
            if not golden.exists():
                if self._update:
                    return self._write_golden(actual, golden)
                pytest.fail(f"golden frame {golden} is missing; create it with "
                            "pytest --update-golden (and review it before committing)", pytrace=False)
            result = compare_pair(name, golden, actual, limits)
            if self._update and (result.max_error is None or result.max_error > 0):
                return self._write_golden(actual, golden)
            if result.failed:
                self._results.mkdir(parents=True, exist_ok=True)
                kept = self._results / f"{Path(name).stem}.result{golden.suffix}"
                kept.write_bytes(actual.read_bytes())
                result.actual = str(kept)
                write_reports([result], self._results, title=f"golden frame {name}")
                from monkey_render.golden_meta import driver_note, golden_renderer

                note = driver_note(golden_renderer(golden.parent), renderer)
                pytest.fail(f"{name} differs from its golden: {result.summary()}\n"
                            f"  images and report: {self._results / 'report.html'}"
                            + (f"\n  note: {note}" if note else ""), pytrace=False)
        return result

    def _write_golden(self, actual: Path, golden: Path):
        from monkey_render.images import commit, temporary_name

        golden.parent.mkdir(parents=True, exist_ok=True)
        tmp = temporary_name(golden)
        tmp.write_bytes(actual.read_bytes())
        commit(tmp, golden)
        self._updated.append(str(golden))
        return None


@pytest.fixture
def golden_frame(request) -> GoldenFrame:
    """Compare a rendered frame with a golden frame (see the module docstring)."""
    return GoldenFrame(request)
