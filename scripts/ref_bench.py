#!/usr/bin/python3
"""Speed of the exact reference (`refrast --mode exact`) against cairo on the same scenes: a
benchmark, not a test (it asserts nothing).

  /usr/bin/python3 scripts/ref_bench.py                  # 1k/10k/100k, 1024^2, painter+depth (~1-2 min)
  /usr/bin/python3 scripts/ref_bench.py --full           # also 1M triangles and 4096^2 (slow)
  /usr/bin/python3 scripts/ref_bench.py --sizes 1000,1000000 --windows 1024,4096 --repeat 5
  /usr/bin/python3 scripts/ref_bench.py --json out.json --bin build/bin
  /usr/bin/python3 scripts/ref_bench.py --bin build/bin --before old/bin   # a change's speed-up

Scenes: N random opaque triangles whose size shrinks with their index (triangle i fits in a disc
of diameter W/2/sqrt(i+1) pixels, at least 1 px, centred anywhere in the W x W window), so the
first ones cover much of the window and most of a large scene is small triangles. Each triangle
has one depth z, so a "depth" scene (depth_test: true, GL_LESS) gives the same image as painting
its triangles far to near: that is what cairo draws for it. With --z vertex every vertex has
its own depth, so triangles cut through each other; cairo then paints by mean depth (the same
work, not the same image).

Times (each figure the median of --repeat runs, the runs of refrast and cairo interleaved so a
change in the machine's load hits both):
  refrast  its own `--json` "ms" (to_window and render; scene parsing and image encoding
           excluded), --threads 1; and --threads 2 on the same scene, interleaved with it.
  cairo    pixman's rasterizer through pycairo on an ARGB32 surface, one core: the path list is
           built first, then only the loop of set_source/move_to/line_to/fill is timed. Each
           path's coverage is composited alone, so shared edges conflate (the exact reference
           does not). "loop" is the same loop with fill replaced by new_path: the Python and
           path-building part of the cairo figure (cairo ms - loop ms ~ pixman's own time).
  warm     refrast's "ms" for the third of three renders of the scene in one `--batch` worker
           (one thread): the earlier renders' memory, faulted in, serves it, as it does in the
           suite's own workers, and as cairo's loop draws into a surface already painted.
  cold     cairo's figure with the making and painting of its surface inside the clock, as
           refrast's own "ms" includes making its image: both sides from no memory (each
           surface a fresh mapping: see MMAP_THRESHOLD).
  before   with --before DIR: that folder's refrast on the same scene, 1 and 2 threads,
           interleaved with the others (each run of each binary in turn), so a change is
           measured against its baseline under the same load.
ratio = refrast ms (1 thread) / cairo ms (the issue's measure: a fresh refrast process against
cairo's loop); warm ratio = warm / cairo ms and cold ratio = refrast ms / cold, the two
like-for-like comparisons (both sides on memory already faulted in, or both from none); speedup = before ms / refrast ms (1 thread); depth/painter = a depth row's refrast ms over its
painter twin's; scaling = refrast ms (1 thread) / refrast ms (2 threads); ns/edge px = refrast
ms (1 thread) per edge pixel (refrast's "edge_pixels"); ns/part = the same per visible part
found in the pixels the exact stage worked on (refrast's "worked_parts": each such pixel's
primitives and background): flat when the cost is linear in that work. The two differ where
many primitives share a pixel: at 1M triangles in 1024^2 an edge pixel holds several. noise = (max - min) / median of a figure's runs, the largest of refrast's and cairo's:
on a shared machine (other jobs on the same cores, vCPUs of different speeds) read ratios, not
milliseconds, and distrust rows whose noise is large.

--json FILE writes {"meta": {...}, "rows": [row, ...]}; a row holds size, window, order,
refrast_ms, refrast_ms_runs, refrast_t2_ms, refrast_t2_ms_runs, refrast_wall_ms, cairo_ms,
cairo_ms_runs, cairo_loop_ms, refrast_warm_ms, refrast_warm_ms_runs, cairo_cold_ms,
cairo_cold_ms_runs, ratio, warm_ratio, cold_ratio, before_ms, before_ms_runs, before_t2_ms, before_ratio,
speedup (the before_ fields null without --before), depth_over_painter (depth rows; null without a painter
twin), thread_scaling, edge_pixels, slow_pixels, worked_pixels, worked_parts,
ns_per_edge_pixel, ns_per_part, noise, repeat.
"""
import argparse
import json
import math
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SEED = 12345
SKIP = 77
# pycairo's surfaces come from calloc. glibc's mmap threshold rises to the size of a freed
# mapping, so from the second 1024^2 surface (4 MiB) on they would be recycled heap pages and
# "cold" would not be; a threshold set in the environment stays fixed (mallopt(3)), keeping
# every surface a fresh mapping. main() re-executes itself with it; refrast runs without it
# (it sets its own allocator policy, core/memory.h).
MMAP_THRESHOLD = ("MALLOC_MMAP_THRESHOLD_", "131072")
CHILD_ENV = {k: v for k, v in os.environ.items() if k != MMAP_THRESHOLD[0]}


def triangles(n, w, vertex_z=False, seed=SEED):
    """[(vertices [(x, y, z)]*3, z, (r, g, b))] in file (painter) order, window coordinates; z
    is the triangle's depth, or with vertex_z the mean of its vertices' own random depths."""
    rng = random.Random(seed)
    out = []
    for i in range(n):
        r = max(0.5, 0.25 * w / math.sqrt(i + 1))  # radius: shrinks with i, at least 1 px across
        cx, cy = rng.uniform(0, w), rng.uniform(0, w)
        verts = []
        z = round(rng.uniform(-0.99, 0.99), 6)  # ortho near -1, far 1: larger z is nearer
        for _ in range(3):
            a, d = rng.uniform(0, 2 * math.pi), r * math.sqrt(rng.random())
            vz = round(rng.uniform(-0.99, 0.99), 6) if vertex_z else z
            verts.append((round(cx + d * math.cos(a), 4), round(cy + d * math.sin(a), 4), vz))
        z = sum(v[2] for v in verts) / 3
        out.append((verts, z, tuple(round(rng.random(), 3) for _ in range(3))))
    return out


def write_scene(path, tris, w, depth):
    scene = {
        "name": path.stem, "width": w, "height": w, "background": [0, 0, 0, 1],
        "projection": {"ortho": [0, w, 0, w, -1, 1]}, "depth_test": depth,
        "primitives": [{"type": "triangle", "vertices": [list(p) for p in v], "color": [*c, 1]}
                       for v, _, c in tris],
    }
    path.write_text(json.dumps(scene, separators=(",", ":")), encoding="utf-8")


def time_refrast(refrast, scene, out, threads=1):
    """(refrast's --json report, process wall ms)."""
    cmd = [str(refrast), "--scene", str(scene), "--out", str(out), "--mode", "exact",
           "--threads", str(threads), "--json"]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, env=CHILD_ENV)
    wall = (time.perf_counter() - t0) * 1e3
    if res.returncode != 0:
        sys.exit(f"ref_bench: {' '.join(cmd)} failed ({res.returncode}): {res.stderr.strip()}")
    return json.loads(res.stdout.splitlines()[-1]), wall


def time_refrast_warm(refrast, scene, out, folder, renders=3):
    """refrast's --json "ms" for the last of `renders` renders of the scene in one `--batch`
    worker: the memory earlier renders faulted in serves it, as in the suite's own workers.
    Not the second: at 10k triangles in 1024^2 four renders in a row took 22-59, 24-47, 19-20
    and 19 ms (three workers), the second still taking fresh pages where the first run's
    freed blocks had been split."""
    args = ["--scene", str(scene), "--out", str(out), "--mode", "exact", "--threads", "1",
            "--json"]
    answers = [folder / f"warm{k}.out" for k in range(renders)]
    errors = [folder / f"warm{k}.err" for k in range(renders)]
    requests = "".join(json.dumps({"args": args, "stdout": str(a), "stderr": str(e)}) + "\n"
                       for a, e in zip(answers, errors))
    res = subprocess.run([str(refrast), "--batch"], input=requests, capture_output=True,
                         text=True, env=CHILD_ENV)
    codes = [json.loads(line)["rc"] for line in res.stdout.splitlines() if line.strip()]
    if res.returncode != 0 or codes != [0] * renders:
        said = " ".join(e.read_text(encoding="utf-8").strip() for e in errors if e.exists())
        sys.exit(f"ref_bench: {refrast} --batch failed ({res.returncode}, {codes}): "
                 f"{said or res.stderr.strip()}")
    return json.loads(answers[-1].read_text(encoding="utf-8").splitlines()[-1])["ms"]


def time_cairo(cairo, tris, w, depth, fill=True, cold=False):
    """ms of the paint loop only; the path list is built before the clock starts. cold: the
    clock starts before the surface is made and painted black (its pages faulted in)."""
    order = sorted(tris, key=lambda t: t[1]) if depth else tris  # far (small z) first
    # Fresh float objects in drawing order (cairo's y runs down): reusing the scene's would
    # make the sorted depth loop chase scattered objects, a Python cost, not pixman's.
    paths = [tuple((x + 0.0, w - y) for x, y, _ in v) + (tuple(k + 0.0 for k in c),)
             for v, _, c in order]
    t_cold = time.perf_counter()
    surface = cairo.ImageSurface(cairo.FORMAT_ARGB32, w, w)
    ctx = cairo.Context(surface)
    ctx.set_source_rgb(0, 0, 0)
    ctx.paint()
    end = ctx.fill if fill else ctx.new_path
    t0 = t_cold if cold else time.perf_counter()
    for a, b, c, (r, g, bl) in paths:
        ctx.set_source_rgb(r, g, bl)
        ctx.move_to(*a)
        ctx.line_to(*b)
        ctx.line_to(*c)
        ctx.close_path()
        end()
    surface.flush()
    return (time.perf_counter() - t0) * 1e3


def csv_ints(text):
    return [int(s) for s in text.split(",") if s]


def noise(runs):
    """(max - min) / median: how far apart a figure's runs were."""
    med = statistics.median(runs)
    return (max(runs) - min(runs)) / med if med > 0 else 0.0


def measure(refrast, cairo, scene, tris, w, depth, repeat, out, threads2, before=None):
    """One row's runs, refrast (1 and 2 threads), the --before refrast and cairo interleaved."""
    ref, ref2, cai, loop, wall, report = [], [], [], [], [], {}
    old, old2, warm, cold = [], [], [], []
    for _ in range(repeat):
        report, ms_wall = time_refrast(refrast, scene, out)
        ref.append(report["ms"])
        wall.append(ms_wall)
        if before:
            old.append(time_refrast(before, scene, out)[0]["ms"])
        cai.append(time_cairo(cairo, tris, w, depth))
        warm.append(time_refrast_warm(refrast, scene, out, out.parent))
        cold.append(time_cairo(cairo, tris, w, depth, cold=True))
        if threads2:
            ref2.append(time_refrast(refrast, scene, out, threads=2)[0]["ms"])
            if before:
                old2.append(time_refrast(before, scene, out, threads=2)[0]["ms"])
        loop.append(time_cairo(cairo, tris, w, depth, fill=False))
    return ref, ref2, cai, loop, wall, report, old, old2, warm, cold


def main():
    if os.environ.get(MMAP_THRESHOLD[0]) != MMAP_THRESHOLD[1]:
        os.execve(sys.executable, [sys.executable, *sys.argv],
                  {**os.environ, MMAP_THRESHOLD[0]: MMAP_THRESHOLD[1]})
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", type=Path, default=ROOT / "build" / "bin", help="folder with refrast")
    ap.add_argument("--sizes", type=csv_ints, default=None,
                    help="triangle counts (default 1000,10000,100000; --full adds 1000000)")
    ap.add_argument("--windows", type=csv_ints, default=None,
                    help="window sides (default 1024; --full adds 4096)")
    ap.add_argument("--full", action="store_true", help="also 1M triangles and 4096^2 (slow)")
    ap.add_argument("--orders", default="painter,depth", help="painter,depth or either")
    ap.add_argument("--repeat", type=int, default=3, help="runs per figure (median)")
    ap.add_argument("--no-threads", action="store_true", help="skip the 2-thread runs")
    ap.add_argument("--z", choices=["triangle", "vertex"], default="triangle",
                    help="one depth per triangle (default) or per vertex (intersecting)")
    ap.add_argument("--before", type=Path, help="folder with a baseline refrast, run interleaved")
    ap.add_argument("--json", type=Path, help="also write the rows to this file")
    ap.add_argument("--keep", type=Path, help="write the scenes here instead of a temporary folder")
    args = ap.parse_args()
    sizes = args.sizes or ([1000, 10000, 100000] + ([1000000] if args.full else []))
    windows = args.windows or ([1024] + ([4096] if args.full else []))
    orders = [o for o in args.orders.split(",") if o]
    if any(o not in ("painter", "depth") for o in orders) or args.repeat < 1:
        sys.exit("ref_bench: --orders takes painter and/or depth; --repeat >= 1")
    try:
        import cairo
    except ImportError:
        print("SKIP: ref_bench: python3-cairo is missing (apt-get install python3-cairo)",
              file=sys.stderr)
        return SKIP
    refrast = args.bin / "refrast"
    if not refrast.is_file():
        sys.exit(f"ref_bench: no {refrast} (build the refrast target or pass --bin)")
    before = args.before / "refrast" if args.before else None
    if before and not before.is_file():
        sys.exit(f"ref_bench: no {before} (--before takes the folder holding refrast)")

    rows = []
    print(f"{'size':>8} {'window':>6} {'order':>7} {'refrast ms':>10} {'cairo ms':>9} "
          f"{'loop ms':>8} {'ratio':>6} {'warm':>6} {'w.ratio':>7} {'c.ratio':>7} {'d/p':>5} {'2 thr':>5} {'ns/edge':>7} {'ns/part':>7} "
          f"{'noise':>5}"
          + (f" {'before':>8} {'b.ratio':>7} {'b.2thr':>6} {'speedup':>7}" if before else ""))
    with tempfile.TemporaryDirectory(prefix="ref_bench.") as tmp:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for w in windows:
            for n in sizes:
                tris = triangles(n, w, args.z == "vertex")
                painter_ms = None
                for order in orders:
                    depth = order == "depth"
                    scene = folder / f"tris_{n}_{w}_{order}.json"
                    write_scene(scene, tris, w, depth)
                    ref, ref2, cai, loop, wall, report, old, old2, warm, cold = measure(
                        refrast, cairo, scene, tris, w, depth, args.repeat,
                        Path(tmp) / "out.png", not args.no_threads, before)
                    row = {"size": n, "window": w, "order": order,
                           "refrast_ms": statistics.median(ref), "refrast_ms_runs": ref,
                           "refrast_t2_ms": statistics.median(ref2) if ref2 else None,
                           "refrast_t2_ms_runs": ref2,
                           "refrast_wall_ms": statistics.median(wall),
                           "cairo_ms": statistics.median(cai), "cairo_ms_runs": cai,
                           "cairo_loop_ms": statistics.median(loop),
                           "refrast_warm_ms": statistics.median(warm),
                           "refrast_warm_ms_runs": warm,
                           "cairo_cold_ms": statistics.median(cold), "cairo_cold_ms_runs": cold,
                           "edge_pixels": report.get("edge_pixels"),
                           "slow_pixels": report.get("slow_pixels"),
                           "worked_pixels": report.get("worked_pixels"),
                           "worked_parts": report.get("worked_parts"), "repeat": args.repeat}
                    row["ratio"] = row["refrast_ms"] / row["cairo_ms"]
                    row["warm_ratio"] = row["refrast_warm_ms"] / row["cairo_ms"]
                    row["cold_ratio"] = row["refrast_ms"] / row["cairo_cold_ms"]
                    row["before_ms"] = statistics.median(old) if old else None
                    row["before_ms_runs"] = old
                    row["before_t2_ms"] = statistics.median(old2) if old2 else None
                    row["before_ratio"] = row["before_ms"] / row["cairo_ms"] if old else None
                    row["speedup"] = row["before_ms"] / row["refrast_ms"] if old else None
                    if order == "painter":
                        painter_ms = row["refrast_ms"]
                    row["depth_over_painter"] = (row["refrast_ms"] / painter_ms
                                                 if depth and painter_ms else None)
                    row["thread_scaling"] = (row["refrast_ms"] / row["refrast_t2_ms"]
                                             if ref2 and row["refrast_t2_ms"] > 0 else None)
                    row["ns_per_edge_pixel"] = (row["refrast_ms"] * 1e6 / row["edge_pixels"]
                                                if row["edge_pixels"] else None)
                    row["ns_per_part"] = (row["refrast_ms"] * 1e6 / row["worked_parts"]
                                          if row["worked_parts"] else None)
                    row["noise"] = max(noise(ref), noise(cai), noise(warm), noise(cold))
                    rows.append(row)
                    fmt = lambda v, f: format(v, f) if v is not None else "-"
                    print(f"{n:>8} {w:>6} {order:>7} {row['refrast_ms']:>10.1f} "
                          f"{row['cairo_ms']:>9.1f} {row['cairo_loop_ms']:>8.1f} "
                          f"{row['ratio']:>6.2f} {row['refrast_warm_ms']:>6.1f} "
                          f"{row['warm_ratio']:>7.2f} {row['cold_ratio']:>7.2f} "
                          f"{fmt(row['depth_over_painter'], '>5.2f'):>5} "
                          f"{fmt(row['thread_scaling'], '>5.2f'):>5} "
                          f"{fmt(row['ns_per_edge_pixel'], '>7.0f'):>7} "
                          f"{fmt(row['ns_per_part'], '>7.0f'):>7} {row['noise']:>5.2f}"
                          + (f" {row['before_ms']:>8.1f} {row['before_ratio']:>7.2f} "
                             f"{fmt(row['before_ms'] / row['before_t2_ms'] if row['before_t2_ms'] else None, '>6.2f'):>6} "
                             f"{row['speedup']:>7.2f}" if old else ""),
                          flush=True)
    if args.json:
        meta = {"refrast": str(refrast), "before": str(before) if before else None, "threads": 1, "threads_scaling": 2, "seed": SEED,
                "z": args.z, "repeat": args.repeat, "cpus": os.cpu_count(),
                "load_average": list(os.getloadavg()),
                "cairo": cairo.cairo_version_string(), "pycairo": cairo.version}
        args.json.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
