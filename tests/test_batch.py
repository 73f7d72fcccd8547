"""Batch files and sweeps, run for real: videos decoded, re-runs skipped, bad jobs refused
before anything renders."""
from __future__ import annotations

import os

import pytest

from conftest import run_cli

SWEEP = """
[defaults]
scene = "solar_system"
frames = 6
size = "96x72"

[[sweeps]]
output = "out/planets-{objects.0.solar_system.planets}-r{objects.0.solar_system.orbit_radius}.mp4"
"objects.0.solar_system.planets" = [1, 2, 3, 4]
"objects.0.solar_system.orbit_radius" = [1.0, 2.0]
"""

NAMES = [f"planets-{p}-r{r}.mp4" for p in (1, 2, 3, 4) for r in (1.0, 2.0)]


def _videos(folder):
    return sorted(n for n in os.listdir(folder) if n.endswith(".mp4"))


def test_a_sweep_expands_runs_in_parallel_and_resumes(tmp_path):
    from test_video import decode

    batch = tmp_path / "sweep.toml"
    batch.write_text(SWEEP)
    dry = run_cli("batch", str(batch), "--dry-run")
    assert dry.returncode == 0, dry.stderr
    assert len(dry.stdout.strip().splitlines()) == 8 and not (tmp_path / "out").exists()
    for name in NAMES:
        assert name in dry.stdout
    proc = run_cli("batch", str(batch), "--jobs", "2")
    assert proc.returncode == 0, proc.stderr
    assert _videos(tmp_path / "out") == sorted(NAMES)
    sizes = set()
    for name in NAMES:
        frames, w, h, fps, codec = decode(tmp_path / "out" / name)
        assert (len(frames), w, h, fps, codec) == (6, 96, 72, 30.0, "h264")
        sizes.add((tmp_path / "out" / name).read_bytes())
    assert len(sizes) == 8  # eight different videos
    table = proc.stdout.strip().splitlines()
    assert table[0].split()[:2] == ["job", "output"] and len(table) == 9
    assert all(line.split()[-1] == "ok" for line in table[1:])
    before = {n: (tmp_path / "out" / n).stat().st_mtime_ns for n in NAMES}
    again = run_cli("batch", str(batch))
    assert again.returncode == 0, again.stderr
    assert all(line.endswith("done before") for line in again.stdout.strip().splitlines()[1:])
    assert before == {n: (tmp_path / "out" / n).stat().st_mtime_ns for n in NAMES}


def test_a_batch_with_one_bad_job_is_refused_before_anything_renders(tmp_path):
    batch = tmp_path / "b.toml"
    batch.write_text(SWEEP + """
[[jobs]]
name = "broken"
output = "out/broken"
set = { "objects.0.solar_system.planets" = -3 }
""")
    proc = run_cli("batch", str(batch))
    assert proc.returncode == 2
    line, = proc.stderr.strip().splitlines()
    assert "jobs[0] (broken)" in line and "objects[0].solar_system.planets" in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("extra, words", [
    ('[[jobs]]\noutput = "out/planets-1-r1.0.mp4"\n', "write the same output"),
    ('[[jobs]]\nname = "x"\n', "no output"),
    ('[[jobs]]\noutput = "o/{nope}.mp4"\n', "no value for {nope}"),
    ('[[jobs]]\noutput = "o"\nframez = 3\n', "unknown key 'framez'"),
    ('[[sweeps]]\noutput = "o/{samples}"\nsamples = []\n', "empty list"),
    ('[[sweeps]]\nzip = true\noutput = "z/{crf}.mp4"\ncrf = [1, 2]\npreset = ["fast"]\n',
     "lists of one length"),
    ('[render]\n', "unknown table 'render'"),
])
def test_bad_batches_are_one_line_exit_2(tmp_path, extra, words):
    batch = tmp_path / "b.toml"
    batch.write_text(SWEEP + extra)
    proc = run_cli("batch", str(batch))
    assert proc.returncode == 2, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert words in line
    assert not (tmp_path / "out").exists()


def test_zip_pairs_values_and_a_failing_job_does_not_stop_the_others(tmp_path):
    batch = tmp_path / "z.toml"
    batch.write_text("""
[defaults]
scene = "solar_system"
frames = 2
size = "64x48"
[[sweeps]]
zip = true
output = "out/p{objects.0.solar_system.planets}-{name}"
name = ["a", "b", "c"]
"objects.0.solar_system.planets" = [1, 2, 900]
""")  # 900 planets pass the schema but not the context's geometry limit: a runtime failure
    proc = run_cli("batch", str(batch))
    assert proc.returncode == 1, proc.stderr
    rows = proc.stdout.strip().splitlines()[1:]
    assert [r.split()[0] for r in rows] == ["a", "b", "c"]
    assert rows[0].endswith("ok") and rows[1].endswith("ok") and "failed" in rows[2]
    assert "GL_MAX_GEOMETRY" in rows[2]
    assert sorted(os.listdir(tmp_path / "out")) == ["p1-a", "p2-b"]
    fast = run_cli("batch", str(batch), "--fail-fast")
    assert fast.returncode == 1
    assert fast.stdout.strip().splitlines()[-1].split()[-1] == "failed" or "failed" in fast.stdout


def test_the_documented_batch_expands_as_described(tmp_path):
    import re

    from conftest import REPO

    text = re.search(r"```toml\n(.*?)```", (REPO / "docs" / "batch.md").read_text(), re.S).group(1)
    batch = tmp_path / "sweep.toml"
    batch.write_text(text)
    proc = run_cli("batch", str(batch), "--dry-run")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1 + 8 + 3
    assert "out/wide.mp4" in lines[0] and "camera.fov_y_deg=80" in lines[0]
    assert [line.split()[1] for line in lines[-3:]] == ["near", "mid", "far"]
    assert "camera.position=[0.0, 0.0, -9.0]" in lines[-1]
