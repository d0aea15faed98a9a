#!/usr/bin/env python3
"""Figures and tables for the sample pages, made with the suite's own programs.

    python3 scripts/figures.py --bin build/bin [--only accum_jitter,overdraw] [--repeat 7]
                               [--no-images] [--no-tables] [--data runs.json]

Writes samples/accum_jitter/img/*.png and samples/overdraw/img/*.png (8-bit RGB, scaled up
3x by pixel replication so single pixels stay visible), prints the time/error tables as
markdown for the pages' README.md, and checks the claim the accum_jitter page makes about the
book's 8-sample set (four of its samples lie on one anti-diagonal of the pixel, so a 45-degree
edge through the pixel's centre is judged by one sample with weight 1/2). Images are read,
scaled (ImageBufAlgo.resample, nearest pixel) and written with OpenImageIO's Python module
(Debian 12: python3-openimageio, which hands pixels over as numpy arrays: python3-numpy);
`bash run.sh figures` installs both. Every scaled figure is checked against its original
pixel by pixel. Without those modules the script stops with exit status 2, unless it is
asked for tables only (--no-images).

Timings depend on the machine and the renderer; the tables print the renderer string the
programs reported, and the pages say where their numbers come from.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

# Debian package of each Python module the images need; checked in main().
MODULE_PACKAGES = {"numpy": "python3-numpy", "OpenImageIO": "python3-openimageio"}
try:
    import OpenImageIO as oiio
    from OpenImageIO import ImageBufAlgo
    import numpy as np
    MISSING_MODULE = None
except ImportError as e:
    MISSING_MODULE = e.name or str(e)

ROOT = Path(__file__).resolve().parent.parent
SCALE = 3


# ------------------------------------------------------------------------------------------------
# Images, through OpenImageIO's Python module (Debian: python3-openimageio, with python3-numpy).

def read_pixels(path):
    """The image at `path` as a numpy uint8 array (height, width, channels), top row first."""
    buf = oiio.ImageBuf(str(path))
    px = buf.get_pixels(oiio.UINT8)
    if buf.has_error or px is None or px.size == 0:
        raise RuntimeError(f"{path}: cannot read: {buf.geterror() or 'no pixels'}")
    return px.reshape(px.shape[0], px.shape[1], -1)


def scale_up(src, dst, factor=SCALE):
    """dst = src without alpha, each pixel repeated factor x factor times."""
    buf = oiio.ImageBuf(str(src))
    px = read_pixels(src)
    h, w, ch = px.shape
    keep = min(ch, 3)
    out = ImageBufAlgo.channels(buf, tuple(range(keep)))
    if not out.has_error:
        out = ImageBufAlgo.resample(out, interpolate=False,
                                    roi=oiio.ROI(0, w * factor, 0, h * factor, 0, 1, 0, keep))
    tmp = Path(dst).with_name("." + Path(dst).name + ".tmp.png")
    if out.has_error or not out.write(str(tmp), oiio.UINT8):
        try:
            tmp.unlink()
        except OSError:
            pass
        raise RuntimeError(f"{dst}: scaling {src} failed: {out.geterror()}")
    tmp.replace(dst)
    # A scaled figure that is not the original, pixel for pixel, is a wrong figure.
    got = read_pixels(dst)
    h2, w2, ch2 = got.shape
    if (w2, h2) != (w * factor, h * factor) or ch2 != keep:
        raise RuntimeError(f"{dst}: {w2}x{h2}x{ch2} after scaling {src} ({w}x{h}x{ch})")
    want = np.repeat(np.repeat(px[:, :, :keep], factor, axis=0), factor, axis=1)
    bad = np.argwhere((got != want).any(axis=2))
    if len(bad):
        y, x = bad[0]
        raise RuntimeError(f"{dst}: pixel ({x}, {y}) differs from {src} after scaling")


# ------------------------------------------------------------------------------------------------
# Running the samples


def run_sample(bin_dir, program, args, repeat):
    cmd = [str(Path(bin_dir) / program), "--json", "--repeat", str(repeat), *map(str, args)]
    p = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if p.returncode == 77:
        return {"skipped": p.stderr.strip(), "command": " ".join(cmd)}
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("{")][-1]
    j = json.loads(line)
    j["command"] = " ".join(cmd[0:1] + cmd[1:])
    return j


def edge_rmse(r):
    return r["metrics"]["edge"]["rmse"]


def pred(r):
    p = r.get("prediction")
    if not p:
        return "n/a"
    return f"{'ok' if p['pass'] else 'MISS'} ({100 * p['fraction_within']:.1f}%)"


def cell(r, what):
    if r is None:
        return "–"
    if "skipped" in r:
        return "skip"
    if what == "err":
        return f"{edge_rmse(r):.4f}"
    if what == "all":
        return f"{r['metrics']['all']['rmse']:.4f}"
    if what == "ms":
        # Median and minimum of the timed frames: on a shared machine the neighbours only
        # ever add time, so the minimum is the steadier estimate of what a frame costs.
        return f"{r['frame_ms']:.1f} ({min(r['frame_ms_all']):.1f})"
    if what == "pred":
        return pred(r)
    raise KeyError(what)


# ------------------------------------------------------------------------------------------------
# accum_jitter


def accum_images(bin_dir, img, tmp, repeat):
    common = ["--filter", "box", "--accum", "fbo"]
    t = Path(tmp)
    run_sample(bin_dir, "accum_jitter", [*common, "--samples", 4, "--pattern", "book",
                                         "--out", t / "book4.png", "--aliased-out",
                                         t / "aliased.png"], 1)
    run_sample(bin_dir, "accum_jitter", [*common, "--samples", 16, "--pattern", "book",
                                         "--out", t / "book16.png", "--ref-out",
                                         t / "reference.png", "--diff-out",
                                         t / "diff_book16.png"], 1)
    for pattern in ("book", "optimized"):
        run_sample(bin_dir, "accum_jitter", [*common, "--samples", 8, "--pattern", pattern,
                                             "--diff-out", t / f"diff_{pattern}8.png"], 1)
    for name in ("aliased", "book4", "book16", "reference", "diff_book16", "diff_book8",
                 "diff_optimized8"):
        scale_up(t / f"{name}.png", img / f"{name}.png")


def accum_table(bin_dir, repeat):
    rows = []
    for n in (1, 2, 4, 8, 16, 32):
        for pattern in ("book", "rooks", "optimized"):
            if pattern != "rooks" and n in (1, 32):
                continue  # the book's Table 10.1 (and so `optimized`) has 2..16 samples only
            runs = {}
            for accum in ("fbo", "legacy"):
                runs[accum] = run_sample(bin_dir, "accum_jitter",
                                         ["--samples", n, "--pattern", pattern, "--accum", accum,
                                          "--filter", "box"], repeat)
            rows.append((n, pattern, runs))
    return rows


def machine():
    """One line naming the CPU and its core count, for the tables' captions."""
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores visible"


def print_accum_table(rows):
    renderer = next((r["renderer"] for _, _, rs in rows for r in rs.values() if "renderer" in r),
                    "?")
    print(f"\n### accum_jitter, perspective scene (192x128), box filter; renderer: {renderer}; "
          f"{machine()}\n")
    print("| N | pattern | edge RMSE fbo | edge RMSE legacy | all-pixel RMSE fbo | ms fbo | "
          "ms legacy | prediction fbo | prediction legacy |")
    print("|  |  |  |  |  | median (min) | median (min) |  |  |")
    print("|---:|---|---:|---:|---:|---:|---:|---|---|")
    for n, pattern, rs in rows:
        f, l = rs["fbo"], rs["legacy"]
        print(f"| {n} | {pattern} | {cell(f, 'err')} | {cell(l, 'err')} | {cell(f, 'all')} | "
              f"{cell(f, 'ms')} | {cell(l, 'ms')} | {cell(f, 'pred')} | {cell(l, 'pred')} |")


# Line families a*i + b*j = c (pixel (i, j) from the bottom left): slopes +-1, +-2 and +-1/2.
LINE_FAMILIES = [(1, 1), (1, -1), (1, 2), (1, -2), (2, 1), (2, -1)]
# Errors up to this are the 8-bit rounding of result and reference, not coverage errors.
NOISE = 2 / 255


def line_check(out_png, ref_png, targets):
    """Error along the lines `targets` = [(a, b, {c, ...}), ...] against every other line of
    the families above: are they the brightest lines of the heatmap?"""

    out = read_pixels(out_png)[:, :, :3].astype(int)
    ref = read_pixels(ref_png)[:, :, :3].astype(int)
    h = out.shape[0]
    err = (np.abs(out - ref).max(axis=2) / 255).tolist()
    diff = (out.sum(axis=2) - ref.sum(axis=2)).tolist()
    lines, hit = {}, []
    for row in range(h):
        j = h - 1 - row
        for i, e in enumerate(err[row]):
            if e <= NOISE:
                continue
            for a, b in LINE_FAMILIES:
                lines.setdefault((a, b, a * i + b * j), []).append(e)
            if any(t[0] * i + t[1] * j in t[2] for t in targets):
                hit.append((e, diff[row][i]))
    others = [sum(v) / len(v) for (a, b, c), v in lines.items()
              if len(v) >= 10 and not any((a, b) == t[:2] and c in t[2] for t in targets)]
    errs = [e for e, _ in hit]
    return {
        "lines": " or ".join(f"{a}*i + {b}*j in {sorted(c)}" for a, b, c in targets),
        "pixels_with_error": len(hit),
        "mean": round(sum(errs) / len(errs), 4) if errs else 0.0,
        "max": round(max(errs), 4) if errs else 0.0,
        "too_bright": sum(1 for _, d in hit if d > 0),
        "too_dark": sum(1 for _, d in hit if d < 0),
        "best_other_line_mean": round(max(others), 4) if others else 0.0,
    }


def check_lines(bin_dir, tmp):
    """The pages' claims about lines of bright error, measured.
    accum_jitter: the book's 8-set has four samples on the anti-diagonal x + y = 1, and the
    perspective scene's checker edge x = 1 runs along x + y = 160 through pixel corners, so
    that line (i + j = 159) is the brightest of the heatmap; other sets lack it. The book's
    16-set does the same on the slope-1/2 edge x = -2 (i - 2j = -32, -31).
    overdraw: the regular 4 x 4 grid has four samples on each pixel diagonal, and the wedges'
    45-degree edges run along both diagonals through the fan's centre, a pixel corner."""
    t = Path(tmp)
    cases = [
        ("accum_jitter", "book 8", ["--samples", 8, "--pattern", "book"], [(1, 1, {159})]),
        ("accum_jitter", "optimized 8", ["--samples", 8, "--pattern", "optimized"],
         [(1, 1, {159})]),
        ("accum_jitter", "rooks 8", ["--samples", 8, "--pattern", "rooks"], [(1, 1, {159})]),
        ("accum_jitter", "book 16", ["--samples", 16, "--pattern", "book"], [(1, 1, {159})]),
        ("accum_jitter", "book 16", ["--samples", 16, "--pattern", "book"],
         [(1, -2, {-32, -31})]),
        ("accum_jitter", "optimized 16", ["--samples", 16, "--pattern", "optimized"],
         [(1, -2, {-32, -31})]),
        ("overdraw", "K=4 box", ["--factor", 4], [(1, 1, {119}), (1, -1, {0})]),
        ("accum_jitter", "wedges, book 16", ["--builtin", "wedges", "--samples", 16],
         [(1, 1, {119}), (1, -1, {0})]),
    ]
    results = []
    for program, label, args, targets in cases:
        out, ref = t / "chk_out.png", t / "chk_ref.png"
        run_sample(bin_dir, program, [*args, "--out", out, "--ref-out", ref], 1)
        results.append({"program": program, "run": label, **line_check(out, ref, targets)})
    return results


# ------------------------------------------------------------------------------------------------
# overdraw


def overdraw_images(bin_dir, img, tmp):
    t = Path(tmp)
    run_sample(bin_dir, "overdraw", ["--factor", 2, "--filter", "box", "--out", t / "k2_box.png",
                                     "--aliased-out", t / "aliased.png"], 1)
    run_sample(bin_dir, "overdraw", ["--factor", 4, "--filter", "box", "--out", t / "k4_box.png",
                                     "--ref-out", t / "reference.png", "--diff-out",
                                     t / "diff_k4_box.png"], 1)
    for f in ("tent", "gaussian"):
        run_sample(bin_dir, "overdraw", ["--factor", 4, "--filter", f, "--out",
                                         t / f"k4_{f}.png"], 1)
    for name in ("aliased", "k2_box", "k4_box", "reference", "diff_k4_box", "k4_tent",
                 "k4_gaussian"):
        scale_up(t / f"{name}.png", img / f"{name}.png")


def overdraw_table(bin_dir, repeat):
    rows = []
    for k in (1, 2, 4):
        for f in ("box", "tent", "gaussian"):
            rows.append((k, f, run_sample(bin_dir, "overdraw", ["--factor", k, "--filter", f],
                                          repeat)))
    return rows


def print_overdraw_table(rows):
    renderer = next((r["renderer"] for _, _, r in rows if "renderer" in r), "?")
    print(f"\n### overdraw, wedges scene (160x120); renderer: {renderer}\n")
    print("| K | samples | filter | judged against | edge RMSE | all-pixel RMSE | ms median (min) "
          "| prediction |")
    print("|---:|---:|---|---|---:|---:|---:|---|")
    for k, f, r in rows:
        print(f"| {k} | {k * k} | {f} | {r.get('reference', '')} | {cell(r, 'err')} | "
              f"{cell(r, 'all')} | {cell(r, 'ms')} | {cell(r, 'pred')} |")


def equal_samples_table(bin_dir, repeat):
    rows = []
    for scene in ("perspective", "wedges"):
        for k, n in ((2, 4), (4, 16)):
            rows.append((scene, n, "overdraw", f"K={k}", run_sample(
                bin_dir, "overdraw", ["--builtin", scene, "--factor", k, "--filter", "box"],
                repeat)))
            for pattern in ("book", "rooks", "optimized"):
                rows.append((scene, n, "accum_jitter", pattern, run_sample(
                    bin_dir, "accum_jitter", ["--builtin", scene, "--samples", n, "--pattern",
                                              pattern, "--accum", "fbo", "--filter", "box"],
                    repeat)))
    return rows


def print_equal_samples_table(rows):
    renderer = next((r["renderer"] for *_, r in rows if "renderer" in r), "?")
    print(f"\n### overdraw vs accum_jitter at equal samples per pixel (box filter, exact "
          f"reference); renderer: {renderer}\n")
    print("| scene | samples | technique | pattern | edge RMSE | all-pixel RMSE | "
          "ms median (min) |")
    print("|---|---:|---|---|---:|---:|---:|")
    for scene, n, tech, what, r in rows:
        print(f"| {scene} | {n} | {tech} | {what} | {cell(r, 'err')} | {cell(r, 'all')} | "
              f"{cell(r, 'ms')} |")


# ------------------------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(description="Make the sample pages' figures and tables.")
    ap.add_argument("--bin", required=True, help="folder with the built programs (build/bin)")
    ap.add_argument("--only", default="accum_jitter,overdraw", help="comma-separated samples")
    ap.add_argument("--repeat", type=int, default=7, help="timed frames per table run")
    ap.add_argument("--no-images", action="store_true", help="tables only")
    ap.add_argument("--no-tables", action="store_true", help="figures only")
    ap.add_argument("--data", help="also write every run's JSON result here")
    a = ap.parse_args(argv)
    if MISSING_MODULE and not a.no_images:
        pkg = MODULE_PACKAGES.get(MISSING_MODULE, "python3-openimageio")
        print(f"figures.py: Python module {MISSING_MODULE} missing: install the Debian package "
              f"{pkg} (for {sys.executable})", file=sys.stderr)
        return 2
    bin_dir = Path(a.bin)
    for prog in a.only.split(","):
        if not (bin_dir / prog).is_file():
            print(f"figures.py: --bin {a.bin}: {prog} not built", file=sys.stderr)
            return 2
    data = {}
    with tempfile.TemporaryDirectory(prefix="aa-figures-") as tmp:
        if "accum_jitter" in a.only.split(","):
            img = ROOT / "samples" / "accum_jitter" / "img"
            img.mkdir(exist_ok=True)
            if not a.no_images:
                accum_images(bin_dir, img, tmp, a.repeat)
                data["lines"] = check_lines(bin_dir, tmp)
                print("\n### lines of bright error (the pages' claims)\n")
                for v in data["lines"]:
                    print(f"- {json.dumps(v)}")
            if not a.no_tables:
                rows = accum_table(bin_dir, a.repeat)
                data["accum_jitter"] = [{"n": n, "pattern": p, "runs": rs} for n, p, rs in rows]
                print_accum_table(rows)
        if "overdraw" in a.only.split(","):
            img = ROOT / "samples" / "overdraw" / "img"
            img.mkdir(exist_ok=True)
            if not a.no_images:
                overdraw_images(bin_dir, img, tmp)
            if not a.no_tables:
                rows = overdraw_table(bin_dir, a.repeat)
                data["overdraw"] = [{"k": k, "filter": f, "run": r} for k, f, r in rows]
                print_overdraw_table(rows)
                eq = equal_samples_table(bin_dir, a.repeat)
                data["equal_samples"] = [{"scene": s, "samples": n, "technique": t,
                                          "variant": w, "run": r} for s, n, t, w, r in eq]
                print_equal_samples_table(eq)
    if a.data:
        Path(a.data).write_text(json.dumps(data, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
