"""Frames per second of ``--jobs 1``, ``--jobs 2`` and a Dask cluster of two single-thread
workers on this machine (a benchmark, not a test).

    python bench/farm.py [--scene coursework] [--size 1024x768] [--frames 240]

Each run renders into a fresh temporary folder; frames/s is the ``end`` event of
``--progress json`` (rendering only: start-up, worker start and GL set-up excluded), and the
whole command's wall time is shown beside it. The Dask scheduler and workers are started as
separate processes, as a user starts them, and stopped afterwards.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BIN = Path(sys.executable).parent


def run(args: list[str], outdir: Path) -> tuple[float, float]:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "monkey_render", *args, "--progress", "json",
                           str(outdir)], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(proc.stderr.strip().splitlines()[-1])
    end = json.loads(proc.stderr.strip().splitlines()[-1])
    return end["rendered"] / end["seconds"], wall


def start_cluster(tmp: Path, workers: int) -> tuple[str, list[subprocess.Popen]]:
    sched = tmp / "scheduler.json"
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port",
                               "0", "--no-dashboard", "--scheduler-file", str(sched)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)]
    while not sched.exists():
        time.sleep(0.1)
    for _ in range(workers):
        procs.append(subprocess.Popen([str(BIN / "dask"), "worker", "--nthreads", "1",
                                       "--no-dashboard", "--scheduler-file", str(sched)],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True))
    from distributed import Client

    address = json.loads(sched.read_text())["address"]
    with Client(address) as client:
        client.wait_for_workers(workers, timeout=120)
    return address, procs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="coursework")
    parser.add_argument("--size", default="1024x768")
    parser.add_argument("--frames", type=int, default=240)
    args = parser.parse_args()
    job = ["--scene", args.scene, "--size", args.size, "--frames", str(args.frames)]
    print(f"{args.scene}, {args.size}, {args.frames} frames, {os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory(prefix="monkey-render-farm-") as tmp:
        tmp = Path(tmp)
        results = {}
        for label, extra in (("--jobs 1", []), ("--jobs 2", ["--jobs", "2"])):
            results[label] = run(job + extra, tmp / label.replace(" ", ""))
        address, procs = start_cluster(tmp, 2)
        try:
            results["Dask, 2 workers"] = run(job + ["--dask", address], tmp / "dask")
        finally:
            for proc in procs:
                os.killpg(proc.pid, signal.SIGTERM)
            for proc in procs:
                proc.wait()
    base = results["--jobs 1"][0]
    for label, (fps, wall) in results.items():
        print(f"{label:16s} {fps:7.1f} frames/s  ({fps / base:.2f} x --jobs 1; command {wall:.1f} s)")


if __name__ == "__main__":
    main()
