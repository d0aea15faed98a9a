#!/usr/bin/env python3
"""Outputs must not depend on the run: same inputs, same bytes.

  samples   every sample (each folder of samples/ with a main.cpp) on each backend: 3 runs
            with the same flags write bit-identical --out, --ref-out, --diff-out and
            --aliased-out files (EXR for the float images, so no 8-bit rounding hides a
            difference) and the same --json line apart from its timings. The reference inside
            the sample must not depend on --threads either (1 vs 2).
  refrast   each mode (exact with its edge mask, emulate, filtered) gives the same bytes with
            AA_THREADS=1, 2 and 3 (3: chunks then straddle the rows unevenly), and twice in a
            row with the same count.

Runs alternate between two --batch workers of the program (scripts/aa_worker.py,
common/core/worker.h; each its own process, so its own address-space layout, and each has run
other checks' runs before, every sample's in turn), except the first run of each sample, which
runs alone: a run in a worker must write the bytes of a run alone, so nothing a render leaves
behind in its process (GL state, caches, stream state) reaches the next.

A backend that cannot run is skipped (exit 77 from the sample). If nothing at all could run,
this exits 77 (SKIP) after saying why; otherwise it prints one line per check and a closing
"N passed, M failed" line, and exits 1 on any failure.

Usage: determinism.py --bin BUILD/bin [--source SOURCE_DIR] [--keep]
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import aa_worker  # noqa: E402
import sample_folders  # noqa: E402  (which samples exist: the sample folders)

SKIP = 77
RUNS = 3
# Per call. The slowest call here renders a 192x128 scene with 8 passes plus its references
# (under 5 s measured on 2 loaded cores); allow for sanitizer builds.
TIMEOUT_S = 300
# --json fields that measure time, and so legitimately differ between runs.
TIMING_KEYS = {"frame_ms", "frame_ms_all", "ms"}


class Suite:
    def __init__(self):
        self.passed = self.failed = self.skipped = 0

    def result(self, name, ok, detail=""):
        print(f"{'PASS' if ok else 'FAIL'}  {name}{': ' + detail if detail else ''}", flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1

    def skip(self, name, why):
        print(f"SKIP  {name}: {why}", flush=True)
        self.skipped += 1


def without_timing(j):
    if isinstance(j, dict):
        return {k: without_timing(v) for k, v in j.items() if k not in TIMING_KEYS}
    if isinstance(j, list):
        return [without_timing(v) for v in j]
    return j


def first_difference(a, b):
    """Where two files' bytes first differ, as text ('' if identical)."""
    with open(a, "rb") as f:
        x = f.read()
    with open(b, "rb") as f:
        y = f.read()
    if x == y:
        return ""
    n = next((i for i in range(min(len(x), len(y))) if x[i] != y[i]), min(len(x), len(y)))
    return f"{os.path.basename(a)} vs {os.path.basename(b)}: sizes {len(x)}/{len(y)}, first " \
           f"difference at byte {n}"


RAN_ALONE = set()  # the samples that have had a run in a process of its own


def run(cmd, cwd, k, env_add=None, alone=False):
    """Run k of a check: (exit status, parsed last --json line or None, stderr). `alone`: in a
    process of its own; otherwise in worker k % 2."""
    if alone:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=TIMEOUT_S,
                           env=dict(os.environ, **(env_add or {})), stdin=subprocess.DEVNULL)
    else:
        p = aa_worker.run(cmd, cwd=cwd, timeout=TIMEOUT_S, env_add=env_add, instance=k % 2)
    j = None
    lines = p.stdout.strip().splitlines()
    if p.returncode == 0 and lines:
        try:
            j = json.loads(lines[-1])
        except json.JSONDecodeError:
            pass
    return p.returncode, j, p.stderr.strip()


def compare_runs(suite, name, folders, files, jsons):
    """All runs against the first: files byte for byte, JSON without timings."""
    problems = []
    for k in range(1, len(folders)):
        for f in files:
            d = first_difference(os.path.join(folders[0], f), os.path.join(folders[k], f))
            if d:
                problems.append(f"run {k + 1}: {d}")
        if without_timing(jsons[k]) != without_timing(jsons[0]):
            problems.append(f"run {k + 1}: --json differs beyond timings")
    suite.result(name, not problems, "; ".join(problems) if problems else
                 f"{len(folders)} runs, {len(files)} files identical")


# ---------------------------------------------------------------------------------------------

def sample_names(source):
    return sample_folders.names(os.path.join(source, "samples") if source else None)


def prime_workers(binary, backend, sample, work):
    """Runs every figure of the sample's sample.json (other settings: other sample counts,
    filters, blend modes, pipelines) in both workers before the checked runs, so that what a
    render leaves behind in its process would show as a difference from the run alone. Their
    own results are judged elsewhere; here they only come first. Returns how many ran."""
    decl = sample_folders.discover().get(sample, {})
    ran = 0
    # The first four figures: enough settings to differ from the checked run's defaults in
    # every sample (each sample.json's first figures vary its main flags), at bounded cost.
    for i, fig in enumerate(decl.get("figures", [])[:4]):
        cwd = os.path.join(work, f"{sample}.{backend}.prime{i}")
        os.mkdir(cwd)
        # A figure names its scene files from the repository's root (figures.py runs there).
        args = [str(sample_folders.ROOT / str(a)) if (sample_folders.ROOT / str(a)).is_file()
                else str(a) for a in fig.get("args", [])]
        program = os.path.join(os.path.dirname(binary), fig.get("program", sample))
        for k in (0, 1):
            status, _, _ = run([program, "--backend", backend, "--repeat", "1", "--json", "--out",
                                f"prime{k}.png"] + args, cwd, k)
            ran += status == 0
    return ran


def check_sample(suite, bindir, work, sample, backend):
    binary = os.path.join(bindir, sample)
    name = f"{sample} --backend {backend}"
    if not os.access(binary, os.X_OK):
        suite.skip(name, f"{sample} is not built")
        return False
    primed = prime_workers(binary, backend, sample, work)
    outputs = ["out.exr", "ref.exr", "diff.png", "aliased.exr"]
    base = ["--backend", backend, "--repeat", "1", "--json", "--out", "out.exr", "--ref-out",
            "ref.exr", "--diff-out", "diff.png", "--aliased-out", "aliased.exr"]
    folders, jsons = [], []
    for k in range(RUNS):
        threads = ["--threads", "1" if k == 0 else "2"]  # the reference must not care
        cwd = os.path.join(work, f"{sample}.{backend}.{k}")
        os.mkdir(cwd)
        # Each sample's first run on a backend that runs is alone: runs in a worker must give
        # its bytes.
        alone = k == 0 and sample not in RAN_ALONE
        status, j, err = run([binary] + base + threads, cwd, k, alone=alone)
        if alone and status == 0:
            RAN_ALONE.add(sample)
        if status == SKIP:
            suite.skip(name, err.splitlines()[-1] if err else "backend unavailable")
            return False
        if status != 0 or j is None:
            suite.result(name, False, f"run {k + 1}: exit {status}: {err[-300:]}")
            return True
        missing = [f for f in outputs if not os.path.isfile(os.path.join(cwd, f))]
        if missing:
            suite.result(name, False, f"run {k + 1} did not write {', '.join(missing)}")
            return True
        folders.append(cwd)
        jsons.append(j)
    compare_runs(suite, name + f" x{RUNS} (reference threads 1, 2, 2; alone, then in two "
                 f"workers after {primed} runs of the sample's figures)", folders, outputs, jsons)
    return True


# ---------------------------------------------------------------------------------------------

def refrast_scene():
    """Seeded mixed scene: triangles (thin and large), lines, points, one moving triangle; edges
    cross many rows so that every thread count splits edge pixels differently."""
    rng = random.Random(1234)
    prims = []
    for _ in range(40):
        c = [rng.uniform(-4, 100), rng.uniform(-4, 68)]
        prims.append({"type": "triangle",
                      "vertices": [[c[0] + rng.uniform(-30, 30), c[1] + rng.uniform(-30, 30), 0]
                                   for _ in range(3)],
                      "color": [round(rng.random(), 3) for _ in range(3)] + [1]})
    for _ in range(8):
        prims.append({"type": "line", "width": rng.choice([1, 1.5, 3]),
                      "vertices": [[rng.uniform(0, 96), rng.uniform(0, 64), 0] for _ in range(2)],
                      "color": [1, 1, rng.random(), 1]})
    for _ in range(6):
        prims.append({"type": "point", "size": rng.choice([1, 2.5, 6]),
                      "position": [rng.uniform(0, 96), rng.uniform(0, 64), 0],
                      "color": [rng.random(), 1, 1, 1]})
    prims.append({"type": "triangle", "vertices": [[10, 10, 0], [40, 14, 0], [20, 50, 0]],
                  "color": [0.2, 0.9, 0.4, 1], "motion": {"translate": [12, 3, 0]}})
    return {"name": "determinism", "width": 96, "height": 64, "background": [0.1, 0.1, 0.2, 1],
            "projection": {"ortho": [0, 96, 0, 64, -1, 1]}, "primitives": prims}


def check_refrast(suite, bindir, work):
    binary = os.path.join(bindir, "refrast")
    if not os.access(binary, os.X_OK):
        suite.skip("refrast", "refrast is not built")
        return False
    scene_path = os.path.join(work, "determinism.json")
    with open(scene_path, "w") as f:
        json.dump(refrast_scene(), f)
    pattern_path = os.path.join(work, "pattern.json")
    with open(pattern_path, "w") as f:  # an asymmetric 5-sample pattern with weights and times
        json.dump([{"position": [0.1, 0.2], "weight": 1, "time": 0.0},
                   {"position": [0.7, 0.1], "weight": 2, "time": 0.25},
                   {"position": [0.45, 0.55], "weight": 1, "time": 0.5},
                   {"position": [0.9, 0.8], "weight": 1, "time": 0.75}, [0.3, 0.95]], f)
    modes = {
        "exact": (["--mode", "exact", "--edge-mask-out", "mask.png"], ["r.exr", "mask.png"]),
        "exact t=0.5": (["--mode", "exact", "--time", "0.5"], ["r.exr"]),
        "emulate grid": (["--mode", "emulate", "--samples-grid", "4", "--filter", "tent"],
                         ["r.exr"]),
        "emulate pattern": (["--mode", "emulate", "--pattern-file", pattern_path, "--pass-bits",
                             "8"], ["r.exr"]),
        "filtered gaussian": (["--mode", "filtered", "--filter", "gaussian"], ["r.exr"]),
    }
    for mode, (args, files) in modes.items():
        folders, jsons = [], []
        failed = False
        for k, threads in enumerate(["1", "2", "3", "3"]):
            cwd = os.path.join(work, f"refrast.{mode.replace(' ', '_')}.{k}")
            os.mkdir(cwd)
            status, j, err = run([binary, "--scene", scene_path, "--out", "r.exr", "--json"] +
                                 args, cwd, k, {"AA_THREADS": threads})
            if status != 0 or j is None:
                suite.result(f"refrast {mode}", False, f"AA_THREADS={threads}: exit {status}: "
                             f"{err[-300:]}")
                failed = True
                break
            if j.get("threads") not in (None, int(threads)):
                suite.result(f"refrast {mode}", False,
                             f"AA_THREADS={threads} ran {j.get('threads')} threads")
                failed = True
                break
            j.pop("threads", None)
            folders.append(cwd)
            jsons.append(j)
        if not failed:
            compare_runs(suite, f"refrast {mode} with AA_THREADS=1,2,3,3", folders, files, jsons)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", help="source tree (to list samples/); default: the known ones")
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    opt = ap.parse_args()
    opt.bin = os.path.abspath(opt.bin)  # the cases run in their own working folders

    suite = Suite()
    work = tempfile.mkdtemp(prefix="aa_determinism.")
    ran = False
    try:
        for sample in sample_names(opt.source):
            for backend in ["osmesa", "egl"]:
                ran |= check_sample(suite, opt.bin, work, sample, backend)
        ran |= check_refrast(suite, opt.bin, work)
    finally:
        if opt.keep:
            print(f"work folder kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    extra = f", {suite.skipped} skipped" if suite.skipped else ""
    print(f"{suite.passed} passed, {suite.failed} failed{extra}")
    if suite.failed:
        return 1
    if not ran:
        print("SKIP: no program could run (not built, or no GL backend)")
        return SKIP
    return 0


if __name__ == "__main__":
    sys.exit(main())
