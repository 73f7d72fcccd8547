"""Memory stays flat over long runs: the peak resident memory of ``monkey-render`` rendering
100 frames and 10,000 frames at 320x240 (a benchmark, not a test).

    python bench/memory.py [--long 10000] [--short 100] [--size 320x240]

Each run is its own process; its peak RSS comes from wait4(2). The frame loop reuses a fixed
set of read-back buffers and keeps counts, not lists, so the two peaks should be within a few
MB of each other.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time


def peak_rss_mb(frames: int, size: str, fmt: str) -> tuple[float, float]:
    """(peak RSS in MB, seconds) of one run."""
    with tempfile.TemporaryDirectory(prefix="monkey-render-mem-") as tmp:
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "monkey_render", "--scene", "solar_system",
                                 "--size", size, "--format", fmt, "--frames", str(frames), "-q",
                                 os.path.join(tmp, "out")])
        _, status, usage = os.wait4(proc.pid, 0)
        seconds = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        sys.exit(f"monkey-render exited with {proc.returncode}")
    return usage.ru_maxrss / 1024, seconds  # ru_maxrss is in KiB on Linux


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", type=int, default=100)
    parser.add_argument("--long", type=int, default=10000)
    parser.add_argument("--size", default="320x240")
    parser.add_argument("--format", default="png")
    args = parser.parse_args()
    short, t_short = peak_rss_mb(args.short, args.size, args.format)
    long, t_long = peak_rss_mb(args.long, args.size, args.format)
    print(f"{args.short:6d} frames: peak RSS {short:7.1f} MB ({t_short:.1f} s)")
    print(f"{args.long:6d} frames: peak RSS {long:7.1f} MB ({t_long:.1f} s)")
    print(f"growth: {long - short:+.1f} MB")


if __name__ == "__main__":
    main()
