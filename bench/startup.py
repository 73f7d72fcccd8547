"""Start-up: seconds from starting ``monkey-render`` to its first frame on disk, for the default
scene at its default size (a benchmark, not a test).

    python bench/startup.py [--runs 5] [--scene coursework]

Starts the installed command in a fresh process each run and polls for frame_0000.png; prints
each run and the median. The procedural skybox is cached after the first run on a machine
(``$MONKEY_RENDER_CACHE``), so the first run of all is reported on its own.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def first_frame_seconds(scene: str) -> float:
    with tempfile.TemporaryDirectory(prefix="monkey-render-start-") as tmp:
        first = os.path.join(tmp, "out", "frame_0000.png")
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "monkey_render", "--scene", scene,
                                 "--frames", "2", "-q", os.path.join(tmp, "out")])
        while not os.path.exists(first):
            if proc.poll() is not None and not os.path.exists(first):
                sys.exit(f"monkey-render exited with {proc.returncode} before its first frame")
            time.sleep(0.001)
        seconds = time.perf_counter() - t0
        proc.wait()
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--scene", default="coursework")
    args = parser.parse_args()
    times = [first_frame_seconds(args.scene) for _ in range(args.runs)]
    print("first frame after: " + ", ".join(f"{t:.2f}" for t in times) + " s")
    print(f"median: {statistics.median(times):.2f} s")


if __name__ == "__main__":
    main()
