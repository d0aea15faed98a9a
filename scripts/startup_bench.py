#!/usr/bin/env python3
"""Start-up cost of the suite's programs: a benchmark, not a test (it asserts nothing).

  python3 scripts/startup_bench.py --bin build/bin              # per-program figures
  python3 scripts/startup_bench.py --bin build/bin --suite test # + share of `ctest` wall time
  python3 scripts/startup_bench.py --summarize LOG --wall S     # share of a finished run

Two figures, the goals of issue 9:
 1. a program that reads or writes no image file starts and exits in <= 30 ms: the wall time
    of `--help` and of bad input refused before any work (whole runs, median of --repeat), and
    the start-up part (CPU before main + modules loaded on demand) of runs that create a GL
    context but write no file (`aa_caps`, `--caps`, `--json` without `--out`);
 2. the test suite and the report spend <= 10% of their wall time in process start-up: every
    program appends its start-up record to $AA_STARTUP_LOG (common/core/startup.h); the share is
    the records' sum over the wall time of the whole run.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOAL_MS = 30.0
GOAL_SHARE = 0.10


def samples(bin_dir):
    names = sorted(p.name for p in (ROOT / "samples").iterdir() if (p / "main.cpp").is_file())
    return [n for n in names if (bin_dir / n).is_file()]


def tools(bin_dir):
    names = sorted(p.name for p in (ROOT / "tools").iterdir() if (p / "main.cpp").is_file())
    return [n for n in names if (bin_dir / n).is_file()]


def read_log(path):
    recs = []
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError:
        return recs
    for line in text.splitlines():
        try:
            recs.append(json.loads(line))
        except ValueError:
            pass
    return recs


def timed_runs(cmd, repeat):
    """Median wall ms of `cmd`, and the median start-up record of its runs."""
    walls, starts = [], []
    for _ in range(repeat):
        with tempfile.NamedTemporaryFile(suffix=".log") as log:
            env = dict(os.environ, AA_STARTUP_LOG=log.name)
            t0 = time.perf_counter()
            p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                               stdin=subprocess.DEVNULL)
            walls.append((time.perf_counter() - t0) * 1e3)
            recs = read_log(log.name)
        starts.append(sum(r["pre_main_ms"] + r["load_ms"] for r in recs) if recs else float("nan"))
    return statistics.median(walls), statistics.median(starts), p.returncode


def per_program(bin_dir, repeat):
    rows = []  # (command text, kind, wall ms, start-up ms, exit status)
    progs = samples(bin_dir) + tools(bin_dir)
    for name in progs:
        rows.append(([name, "--help"], "whole run"))
    for name in samples(bin_dir):
        rows.append(([name, "--repeat", "abc"], "whole run"))
        rows.append(([name, "--caps", "--json"], "start-up"))
        rows.append(([name, "--builtin", "edge", "--json", "--repeat", "1"], "start-up"))
    if "aa_caps" in progs:
        rows.append((["aa_caps", "--json"], "start-up"))
    if "imgcompare" in progs:
        rows.append((["imgcompare", "--fail", "-1", "a.png", "b.png"], "whole run"))
    out = []
    for args, kind in rows:
        wall, start, rc = timed_runs([str(bin_dir / args[0])] + args[1:], repeat)
        judged = wall if kind == "whole run" else start
        out.append({"command": " ".join(args), "judged": kind, "wall_ms": round(wall, 1),
                    "startup_ms": round(start, 1), "exit": rc,
                    "meets_goal": judged <= GOAL_MS})
    return out


def share(log, wall_s, jobs=1):
    recs = read_log(log)
    start_s = sum(r["pre_main_ms"] + r["load_ms"] for r in recs) / 1e3
    by_prog = {}
    for r in recs:
        by_prog[r["program"]] = by_prog.get(r["program"], 0.0) + (r["pre_main_ms"] + r["load_ms"]) / 1e3
    return {"processes": len(recs), "startup_s": round(start_s, 2), "wall_s": round(wall_s, 1),
            "jobs": jobs,
            "share": round(start_s / wall_s, 4) if wall_s > 0 else None,
            "share_of_cores": round(start_s / (wall_s * jobs), 4) if wall_s > 0 else None,
            "by_program_s": {k: round(v, 2) for k, v in sorted(by_prog.items(), key=lambda kv: -kv[1])}}


def share_line(what, s):
    line = (f"{what}: {s['processes']} program processes spent {s['startup_s']:.2f} s (CPU) in "
            f"start-up, {100 * (s['share'] or 0):.1f}% of {s['wall_s']:.1f} s wall")
    if s["jobs"] > 1:  # parallel jobs: start-up CPU against the CPU time the run had
        line += (f", {100 * (s['share_of_cores'] or 0):.1f}% of wall x {s['jobs']} jobs")
    return line + f" (goal <= {100 * GOAL_SHARE:.0f}%)"


def run_suite(cmd, jobs=1):
    with tempfile.NamedTemporaryFile(suffix=".log", delete=False) as f:
        log = f.name
    try:
        env = dict(os.environ, AA_STARTUP_LOG=log)
        t0 = time.monotonic()
        p = subprocess.run(cmd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
        wall = time.monotonic() - t0
        return share(log, wall, jobs), p.returncode
    finally:
        os.unlink(log)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(ROOT / "build" / "bin"))
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--suite", choices=["none", "test", "report", "both"], default="none",
                    help="also run the test suite (ctest) and/or the quick report under the log")
    ap.add_argument("--summarize", metavar="LOG", help="only print the share of a finished run")
    ap.add_argument("--wall", type=float, help="with --summarize: the run's wall seconds")
    ap.add_argument("--what", default="run", help="with --summarize: what the run was")
    ap.add_argument("--jobs", type=int, default=1,
                    help="with --summarize: parallel jobs the run had (its share of cores)")
    ap.add_argument("--json", help="also write the figures to this file")
    a = ap.parse_args()
    if a.summarize:
        if not a.wall:
            ap.error("--summarize needs --wall")
        print(share_line(a.what, share(a.summarize, a.wall, a.jobs)))
        return 0
    bin_dir = Path(a.bin).resolve()
    if not bin_dir.is_dir():
        print(f"startup_bench.py: --bin {a.bin}: not a folder", file=sys.stderr)
        return 2
    results = {"per_program": per_program(bin_dir, a.repeat), "suites": {}}
    print(f"{'command':58} {'judged':9} {'wall ms':>8} {'start-up ms':>11}  goal {GOAL_MS:.0f} ms")
    for r in results["per_program"]:
        print(f"{r['command']:58} {r['judged']:9} {r['wall_ms']:8.1f} {r['startup_ms']:11.1f}  "
              f"{'met' if r['meets_goal'] else 'NOT met'}")
    build = bin_dir.parent
    jobs = os.cpu_count() or 2
    suites = {"test": ["ctest", "--test-dir", str(build), "-j", str(jobs)],
              "report": [sys.executable, str(ROOT / "scripts" / "report.py"), "--bin", str(bin_dir),
                         "--out", tempfile.mkdtemp(prefix="aa-bench-report-"), "--quick"]}
    for name in (["test", "report"] if a.suite == "both" else [a.suite] if a.suite != "none" else []):
        s, rc = run_suite(suites[name], jobs if name == "test" else 1)
        s["exit"] = rc
        results["suites"][name] = s
        print(share_line(name, s) + (f" [exit {rc}]" if rc else ""))
        print("  by program (s): " + ", ".join(f"{k} {v}" for k, v in list(s["by_program_s"].items())[:6]))
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
