"""Farm runs as farms run them: real processes, real kill -9 and SIGKILLed Dask workers, real
schedulers; resume, verify, shards, JSON progress, --jobs and --dask."""
from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import run_cli, start_cli

SMALL = ("--scene", "solar_system", "--size", "160x120")


def frames_of(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.glob("frame_*"))}


def events(stderr: str) -> list[dict]:
    """The JSON lines of --progress json (every line must be one)."""
    lines = stderr.strip().splitlines()
    bad = [line for line in lines if not line.startswith("{")]
    assert not bad, f"not JSON on stderr: {bad[:3]}"
    return [json.loads(line) for line in lines]


def rendered(stderr: str) -> list[int]:
    return sorted(e["index"] for e in events(stderr) if e.get("status") == "rendered")


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict[str, bytes]:
    """Frames 0-59 of SMALL, rendered in one uninterrupted serial run."""
    out = tmp_path_factory.mktemp("reference") / "out"
    proc = run_cli(*SMALL, "--frames", "60", "-q", str(out))
    assert proc.returncode == 0, proc.stderr
    return frames_of(out)


def test_kill_9_mid_run_then_a_rerun_renders_only_what_is_missing(tmp_path):
    args = ("--scene", "solar_system", "--size", "320x240", "--frames", "400")
    full = run_cli(*args, "-q", str(tmp_path / "full"))
    assert full.returncode == 0, full.stderr
    out = tmp_path / "out"
    proc = start_cli(*args, "-q", str(out), stderr=subprocess.DEVNULL)
    while len(list(out.glob("frame_*"))) < 40:
        assert proc.poll() is None, "the run ended before it could be killed"
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = set(frames_of(out))
    assert 40 <= len(before) < 400
    again = run_cli(*args, "--progress", "json", str(out))
    assert again.returncode == 0, again.stderr
    log = events(again.stderr)
    start, end = log[0], log[-1]
    assert start["event"] == "start" and end["event"] == "end" and end["status"] == "ok"
    assert end["rendered"] + end["skipped"] == 400
    assert end["skipped"] >= len(before) - 1 - 4  # at most the frames in flight are redone
    assert end["rendered"] == len(rendered(again.stderr)) < 400 - 35
    assert frames_of(out) == frames_of(tmp_path / "full")  # byte-identical
    assert not [n for n in os.listdir(out) if n.endswith(".part")]
    assert run_cli("verify", str(out)).returncode == 0


def test_a_finished_job_renders_nothing_and_says_so(tmp_path, reference):
    out = tmp_path / "out"
    assert run_cli(*SMALL, "--frames", "60", "-q", str(out)).returncode == 0
    again = run_cli(*SMALL, "--frames", "60", "--progress", "json", str(out))
    assert again.returncode == 0
    end = events(again.stderr)[-1]
    assert end["rendered"] == 0 and end["skipped"] == 60
    said = run_cli(*SMALL, "--frames", "60", str(out))
    assert "already done" in said.stderr and "nothing to render" in said.stderr
    assert frames_of(out) == reference


def test_only_a_deleted_and_a_corrupted_frame_are_rendered_again(tmp_path, reference):
    out = tmp_path / "out"
    assert run_cli(*SMALL, "--frames", "60", "-q", str(out)).returncode == 0
    (out / "frame_0007.png").unlink()
    damaged = bytearray((out / "frame_0031.png").read_bytes())
    damaged[100] ^= 0xFF  # same size, different bytes: only the hash can tell
    (out / "frame_0031.png").write_bytes(bytes(damaged))
    with open(out / "manifest.jsonl", "a") as fh:
        fh.write('{"type": "frame", "job": "trunc')  # a kill mid-write leaves half a line
    verify = run_cli("verify", str(out))
    assert verify.returncode == 1
    assert verify.stdout.splitlines() == [
        "frame_0007.png: missing", "frame_0031.png: damaged: its SHA-256 differs from the manifest's"]
    again = run_cli(*SMALL, "--frames", "60", "--progress", "json", str(out))
    assert again.returncode == 0, again.stderr
    assert rendered(again.stderr) == [7, 31]
    assert frames_of(out) == reference
    assert run_cli("verify", str(out)).returncode == 0


def test_a_different_job_is_refused_naming_what_differs_unless_overwrite(tmp_path):
    out = tmp_path / "out"
    assert run_cli(*SMALL, "--frames", "5", "-q", str(out)).returncode == 0
    before = frames_of(out)
    other = run_cli("--scene", "solar_system", "--size", "160x120", "--samples", "4",
                    "--frames", "5", "-q", str(out))
    assert other.returncode == 2
    line, = other.stderr.strip().splitlines()
    assert "holds frames of another job" in line and "scene.output.samples: 1 there, 4 here" in line
    assert "--overwrite" in line
    assert frames_of(out) == before
    over = run_cli("--scene", "solar_system", "--size", "160x120", "--samples", "4",
                   "--frames", "5", "--overwrite", "--progress", "json", str(out))
    assert over.returncode == 0, over.stderr
    assert rendered(over.stderr) == [0, 1, 2, 3, 4]
    assert frames_of(out) != before
    assert run_cli("verify", str(out)).returncode == 0


def test_an_edited_mesh_at_the_same_path_is_another_job(tmp_path):
    import trimesh

    mesh = tmp_path / "m.stl"
    trimesh.creation.box(extents=(1, 1, 1)).export(mesh)
    out = tmp_path / "out"
    assert run_cli(*SMALL, "--mesh", str(mesh), "--frames", "2", "-q", str(out)).returncode == 0
    trimesh.creation.box(extents=(1, 2, 1)).export(mesh)
    proc = run_cli(*SMALL, "--mesh", str(mesh), "--frames", "2", "-q", str(out))
    assert proc.returncode == 2 and "objects[0].mesh" in proc.stderr


def test_temporary_files_of_dead_runs_are_removed_and_never_taken_for_frames(tmp_path):
    from monkey_render.images import temporary_name

    out = tmp_path / "out"
    out.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    mine = temporary_name(out / "frame_0001.png")
    stale = mine.with_name(mine.name.replace(f"-{os.getpid()}.part", f"-{dead.pid}.part"))
    stale.write_bytes(b"half a frame")
    live = mine  # this test process is alive: its temporary file must stay
    live.write_bytes(b"in progress")
    elsewhere = out / ".frame_0002.png.otherhost-1.part"
    elsewhere.write_bytes(b"another machine's")
    proc = run_cli(*SMALL, "--frames", "3", "-q", str(out))
    assert proc.returncode == 0, proc.stderr
    assert not stale.exists() and live.exists() and elsewhere.exists()
    assert sorted(frames_of(out)) == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]


def test_progress_json_lines_parse_and_add_up(tmp_path):
    proc = run_cli(*SMALL, "--range", "2-20x3,40", "--progress", "json", str(tmp_path / "o"))
    assert proc.returncode == 0, proc.stderr
    log = events(proc.stderr)
    assert [e["event"] for e in log] == ["start"] + ["frame"] * 8 + ["end"]
    start, end = log[0], log[-1]
    assert start["frames"] == 8 and start["to_render"] == 8 and start["skipped"] == 0
    assert len(start["job"]) == 64 and "llvmpipe" in start["renderer"]
    frames = [e for e in log if e["event"] == "frame"]
    assert sorted(e["index"] for e in frames) == [2, 5, 8, 11, 14, 17, 20, 40]
    assert all(e["ms"] > 0 and Path(e["path"]).name == f"frame_{e['index']:04d}.png" for e in frames)
    assert end == {**end, "event": "end", "status": "ok", "rendered": 8, "skipped": 0}


@pytest.mark.parametrize("args, words", [
    (["--range", "10-1"], "reversed"),
    (["--range", "1-5,4"], "twice"),
    (["--range", "1-3", "--frames", "3"], "--range names the frames itself"),
    (["--shard", "3/3"], "0 <= I < N"),
    (["--shard", "auto"], "neither JOB_COMPLETION_INDEX"),
    (["--jobs", "0"], "jobs 0"),
    (["--chunk-size", "0"], "chunk size 0"),
])
def test_bad_farm_options_are_one_line_exit_2(tmp_path, args, words):
    proc = run_cli(*SMALL, *args, "-q", "out", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert words in line
    assert not (tmp_path / "out").exists()


def test_verify_needs_a_manifest(tmp_path):
    proc = run_cli("verify", str(tmp_path))
    assert proc.returncode == 2 and "no manifest" in proc.stderr


def test_three_concurrent_shards_cover_the_frames_once_byte_identical(tmp_path, reference):
    out = tmp_path / "out"
    procs = [start_cli(*SMALL, "--frames", "60", "--shard", f"{i}/3", "--progress", "json",
                       str(out), stderr=subprocess.PIPE, text=True)
             for i in range(3)]
    logs = [p.communicate(timeout=300)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], logs
    parts = [rendered(log) for log in logs]
    assert parts == [list(range(0, 20)), list(range(20, 40)), list(range(40, 60))]
    assert frames_of(out) == reference
    assert sorted(p.name for p in out.glob("manifest*")) == [
        f"manifest.shard-{i}-of-3.jsonl" for i in range(3)]
    verify = run_cli("verify", str(out))
    assert verify.returncode == 0 and "all 60 frames verified" in verify.stderr
    again = run_cli(*SMALL, "--frames", "60", "--progress", "json", str(out))
    assert events(again.stderr)[-1]["rendered"] == 0  # the whole job sees the shards' frames


@pytest.mark.parametrize("env, part", [
    ({"JOB_COMPLETION_INDEX": "1", "MONKEY_RENDER_SHARDS": "3"}, range(20, 40)),
    ({"SLURM_ARRAY_TASK_ID": "3", "SLURM_ARRAY_TASK_MIN": "1", "SLURM_ARRAY_TASK_COUNT": "3"},
     range(40, 60)),
])
def test_shard_auto_reads_kubernetes_and_slurm(tmp_path, reference, env, part):
    proc = run_cli(*SMALL, "--frames", "60", "--shard", "auto", "--progress", "json",
                   str(tmp_path / "o"), env=env)
    assert proc.returncode == 0, proc.stderr
    assert rendered(proc.stderr) == list(part)
    assert frames_of(tmp_path / "o") == {f"frame_{k:04d}.png": reference[f"frame_{k:04d}.png"]
                                         for k in part}


def test_two_local_worker_processes_write_the_serial_bytes(tmp_path, reference):
    proc = run_cli(*SMALL, "--frames", "60", "--jobs", "2", "--chunk-size", "3", "--progress",
                   "json", str(tmp_path / "o"))
    assert proc.returncode == 0, proc.stderr
    end = events(proc.stderr)[-1]
    assert end["rendered"] == 60
    workers = end["workers"]
    assert sum(w["frames"] for w in workers.values()) == 60
    assert all(w["contexts"] == 1 for w in workers.values())  # one context per process
    assert all(int(w.split(":")[-1]) != os.getpid() for w in workers)
    assert frames_of(tmp_path / "o") == reference


# --- A real Dask cluster: a scheduler and workers started as separate processes, as users do.

class Cluster:
    def __init__(self, tmp: Path):
        self.tmp = tmp
        self.file = tmp / "scheduler.json"
        self.procs: list[subprocess.Popen] = []
        self._start("dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                    "--no-dashboard", "--scheduler-file", str(self.file))
        deadline = time.monotonic() + 120
        while not self.file.exists():
            assert time.monotonic() < deadline, "the Dask scheduler did not start"
            time.sleep(0.1)
        self.address = json.loads(self.file.read_text())["address"]

    def _start(self, *args: str) -> subprocess.Popen:
        exe = Path(sys.executable).parent / args[0]
        log = open(self.tmp / f"{args[1]}-{len(self.procs)}.log", "w")
        proc = subprocess.Popen([str(exe), *args[1:]], stdout=log, stderr=subprocess.STDOUT,
                                cwd=self.tmp, start_new_session=True)
        self.procs.append(proc)
        return proc

    def worker(self, nthreads: int = 1) -> None:
        self._start("dask", "worker", "--nthreads", str(nthreads), "--no-dashboard",
                    "--scheduler-file", str(self.file))

    def wait_for_workers(self, n: int) -> dict[str, int]:
        """{worker address: pid of the worker process} once n workers are there."""
        from distributed import Client

        with Client(self.address, timeout="60s") as client:
            client.wait_for_workers(n, timeout=120)
            return client.run(os.getpid)

    def close(self) -> None:
        for proc in self.procs:
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for proc in self.procs:
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("dask"))
    try:
        c.worker()
        c.worker()
        c.wait_for_workers(2)
        yield c
    finally:
        c.close()


def test_a_dask_cluster_writes_the_serial_bytes_with_one_context_per_worker(tmp_path, cluster,
                                                                            reference):
    out = tmp_path / "o"
    proc = run_cli(*SMALL, "--frames", "60", "--dask", cluster.address, "--chunk-size", "4",
                   "--progress", "json", str(out))
    assert proc.returncode == 0, proc.stderr
    end = events(proc.stderr)[-1]
    assert end["rendered"] == 60 and len(end["workers"]) == 2  # both workers took chunks
    assert all(w["contexts"] == 1 for w in end["workers"].values())
    assert frames_of(out) == reference
    assert run_cli("verify", str(out)).returncode == 0
    again = run_cli(*SMALL, "--frames", "60", "--dask", cluster.address, "--progress", "json",
                    str(out))
    assert events(again.stderr)[-1]["rendered"] == 0  # resume works through Dask too


def test_a_worker_killed_mid_run_still_ends_in_a_complete_verified_folder(tmp_path, cluster):
    args = ("--scene", "coursework", "--size", "480x360", "--frames", "240")
    serial = run_cli(*args, "-q", str(tmp_path / "serial"))
    assert serial.returncode == 0
    pids = cluster.wait_for_workers(2)
    out = tmp_path / "o"
    proc = start_cli(*args, "--dask", cluster.address, "--chunk-size", "5", "--progress", "json",
                     str(out), stderr=subprocess.PIPE, text=True)
    while len(list(out.glob("frame_*"))) < 20:
        assert proc.poll() is None, "the run ended before a worker could be killed"
        time.sleep(0.01)
    victim = sorted(pids.values())[0]
    os.kill(victim, signal.SIGKILL)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    assert events(err)[-1]["rendered"] == 240
    assert frames_of(out) == frames_of(tmp_path / "serial")
    assert run_cli("verify", str(out)).returncode == 0
    assert not [n for n in os.listdir(out) if n.endswith(".part") and f"-{victim}." not in n]
    cluster.wait_for_workers(2)  # the nanny restarts it, for the tests after this one


def test_a_worker_with_more_than_one_thread_is_refused(tmp_path):
    c = Cluster(tmp_path)
    try:
        c.worker(nthreads=2)
        c.wait_for_workers(1)
        proc = run_cli(*SMALL, "--frames", "3", "--dask", c.address, "-q", str(tmp_path / "o"))
        assert proc.returncode == 2
        line, = proc.stderr.strip().splitlines()
        assert "runs 2 threads" in line and "--nthreads 1" in line
        assert not (tmp_path / "o").exists()
    finally:
        c.close()


def test_an_unreachable_scheduler_is_one_line(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # nothing listens there once closed
    proc = run_cli(*SMALL, "--frames", "2", "--dask", f"tcp://127.0.0.1:{port}", "-q",
                   str(tmp_path / "o"))
    assert proc.returncode == 1
    line, = proc.stderr.strip().splitlines()
    assert "cannot reach the Dask scheduler" in line


def test_without_dask_installed_dask_runs_say_what_to_install(tmp_path):
    shim = tmp_path / "shim"
    shim.mkdir()
    (shim / "distributed.py").write_text("raise ImportError('no distributed here')\n")
    proc = run_cli(*SMALL, "--frames", "2", "--dask", "tcp://127.0.0.1:1", "-q", str(tmp_path / "o"),
                   env={"PYTHONPATH": str(shim)})
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "monkey-render: error: --dask needs Dask: pip install 'monkey-render[dask]'"]


def test_sigterm_stops_a_multi_process_run_cleanly_and_the_rerun_completes(tmp_path):
    args = ("--scene", "solar_system", "--size", "320x240", "--frames", "1500", "--jobs", "2",
            "--chunk-size", "10")
    out = tmp_path / "o"
    proc = start_cli(*args, "-q", str(out), stderr=subprocess.PIPE, text=True)
    while len(list(out.glob("frame_*"))) < 30:
        assert proc.poll() is None, "the run ended before it could be stopped"
        time.sleep(0.01)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1].endswith("interrupted; frames already written are "
                                                  "complete, none is half-written")
    assert len(list(out.glob("frame_*"))) < 1500
    assert not [n for n in os.listdir(out) if n.endswith(".part")]  # workers finished theirs
    again = run_cli(*args, "--progress", "json", str(out))
    assert again.returncode == 0, again.stderr
    end = events(again.stderr)[-1]
    assert end["skipped"] >= 30 and end["rendered"] + end["skipped"] == 1500
    assert run_cli("verify", str(out)).returncode == 0


def test_a_different_job_started_while_one_runs_is_refused_and_stale_locks_are_removed(tmp_path):
    out = tmp_path / "o"
    first = start_cli("--scene", "solar_system", "--size", "320x240", "--frames", "3000", "-q",
                      str(out), stderr=subprocess.PIPE, text=True)
    try:
        while not list(out.glob("frame_*")):
            assert first.poll() is None
            time.sleep(0.01)
        locks = list(out.glob(".frames.monkey-render-lock.*"))
        assert len(locks) == 1 and locks[0].name.endswith(f"-{first.pid}")
        other = run_cli("--scene", "solar_system", "--size", "320x240", "--samples", "4",
                        "--frames", "3", "--overwrite", "-q", str(out))
        assert other.returncode == 2
        line, = other.stderr.strip().splitlines()
        assert "another job is being written there right now" in line
        same = run_cli("--scene", "solar_system", "--size", "320x240", "--range", "2990-2999",
                       "-q", str(out))  # the same job beside it is welcome
        assert same.returncode == 0, same.stderr
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=120)
    assert not list(out.glob(".frames.monkey-render-lock.*"))  # released on the way out
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = locks[0].with_name(locks[0].name.rsplit("-", 1)[0] + f"-{dead.pid}")
    stale.write_text("some other job\n")
    again = run_cli("--scene", "solar_system", "--size", "320x240", "--samples", "4",
                    "--frames", "3", "--overwrite", "-q", str(out))
    assert again.returncode == 0, again.stderr  # a dead process's lock does not count
    assert not stale.exists()


def test_a_batch_runs_its_jobs_on_a_dask_cluster(tmp_path, cluster):
    batch = tmp_path / "b.toml"
    batch.write_text("""
[defaults]
scene = "solar_system"
frames = 4
size = "64x48"
[[sweeps]]
output = "out/p{objects.0.solar_system.planets}"
"objects.0.solar_system.planets" = [1, 2, 3]
[[jobs]]
output = "out/v.webm"
""")
    proc = run_cli("batch", str(batch), "--dask", cluster.address)
    assert proc.returncode == 0, proc.stderr
    rows = proc.stdout.strip().splitlines()[1:]
    assert len(rows) == 4 and all(r.endswith(" ok") for r in rows)
    for planets in (1, 2, 3):
        assert run_cli("verify", str(tmp_path / "out" / f"p{planets}")).returncode == 0
    assert (tmp_path / "out" / "v.webm").stat().st_size > 0


def test_objects_can_be_addressed_by_name(tmp_path):
    scene = tmp_path / "named.toml"
    scene.write_text('[output]\nsize = [96, 72]\n[[objects]]\nname = "sun"\n')
    base = ("--scene", str(scene), "--range", "0", "--progress", "json")
    by_name = run_cli(*base, "--set", "objects.sun.solar_system.planets=0", str(tmp_path / "a"))
    by_index = run_cli(*base, "--set", "objects.0.solar_system.planets=0", str(tmp_path / "b"))
    assert by_name.returncode == 0 and by_index.returncode == 0, by_name.stderr
    assert frames_of(tmp_path / "a") == frames_of(tmp_path / "b")
    plain = run_cli("--scene", str(scene), "--range", "0", "-q", str(tmp_path / "c"))
    assert plain.returncode == 0 and frames_of(tmp_path / "c") != frames_of(tmp_path / "a")
