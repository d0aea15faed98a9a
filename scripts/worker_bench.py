#!/usr/bin/env python3
"""What a run costs as a process of its own and inside a --batch worker (common/core/worker.h).

    python3 scripts/worker_bench.py --bin build/bin [--runs 20]

For each case (a program and its arguments) it runs the case --runs times in one worker and
--runs times as separate processes, interleaved (a worker run, then a process run, ...) so that
the machine's load falls on both alike, and prints the median wall and CPU seconds per run of
each and their difference: what a process pays to start (the dynamic loader binding
OpenImageIO's ~260 libraries, libOSMesa and LLVM) that a worker's later runs do not. The CPU of
a process run is its rusage (children); a worker run's is the worker's own count for that run.
A benchmark, not a test: it prints numbers and exits 0.
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import aa_worker  # noqa: E402


def cases(bin_dir, out):
    scene = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenes",
                         "wedges.json")
    return [
        ("imgcompare --help", [os.path.join(bin_dir, "imgcompare"), "--help"]),
        ("refrast exact, PNG", [os.path.join(bin_dir, "refrast"), "--scene", scene, "--out", out]),
        ("overdraw egl, PNG", [os.path.join(bin_dir, "overdraw"), "--backend", "egl",
                                   "--scene", scene, "--out", out, "--json", "--repeat", "1"]),
        ("overdraw osmesa, PNG", [os.path.join(bin_dir, "overdraw"), "--backend",
                                      "osmesa", "--scene", scene, "--out", out, "--json",
                                      "--repeat", "1"]),
    ]


def process_run(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, stdin=subprocess.DEVNULL)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return p.returncode, wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--runs", type=int, default=20)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.png")
        print(f"{'case':26} {'process wall':>12} {'worker wall':>11} {'process cpu':>11} "
              f"{'worker cpu':>10}  (median s per run, {a.runs} runs each)")
        for name, cmd in cases(a.bin, out):
            first = aa_worker.run(cmd, timeout=300)  # the worker's start, not counted
            if first.returncode not in (0,):
                print(f"{name:26} skipped: exit {first.returncode}: {first.stderr.strip()[-120:]}")
                continue
            pw, pc, ww, wc = [], [], [], []
            for _ in range(a.runs):
                t0 = time.monotonic()
                r = aa_worker.run(cmd, timeout=300)
                ww.append(time.monotonic() - t0)
                wc.append(r.cpu_s)
                rc, wall, cpu = process_run(cmd)
                pw.append(wall)
                pc.append(cpu)
            m = statistics.median
            print(f"{name:26} {m(pw):12.3f} {m(ww):11.3f} {m(pc):11.3f} {m(wc):10.3f}")
        print(f"load average {os.getloadavg()[0]:.1f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
