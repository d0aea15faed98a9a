#!/usr/bin/env python3
"""Every sample's --check on one driver and backend: it judges or it refuses, never neither.

For each sample (scripts/sample_folders.py) two runs with --check --json:
  defaults  the sample's own default scene and flags: they must be a valid --check;
  ties      a scene whose edges run exactly through sample positions, where only the driver's
            tie-breaking rule decides and the emulation must model that rule: a fan about a
            pixel centre whose shared edges (0, 45, 90, 135 degrees, slopes 1/2 and 2) pass
            through pixel centres, and a square on x = k + 3/8, y = k + 5/8 (llvmpipe's 4x
            positions, overdraw's 4 x 4 grid). Vertices lie on the 1/8-pixel grid, which 4
            subpixel bits (softpipe) hold exactly.
A run passes when it exits 0 with a verdict in its --json: `prediction` (the emulation judged
the image) or `check` (a bound against the reference, where a sample's technique has no exact
model: smooth_lines, texture_brush),
and is a known SKIP when it exits 77 printing `SKIP: <sample>: <reason>` (the reason is listed).
It fails on exit 1 (the image missed the prediction), on any other status, and on an exit 0
whose --json holds no prediction: a --check that judged nothing.

The driver is chosen by the environment (GALLIUM_DRIVER); the renderer each run reports is
printed, and --markdown FILE writes the rows of the README's driver table.

Usage: driver_checks.py --bin BUILD/bin --backend osmesa|egl [--only REGEX] [--markdown FILE]
Prints one line per run and "N passed, M failed, K skipped"; exit 1 on a failure, 77 when every
run was skipped.
"""
import argparse
import json
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import aa_worker  # noqa: E402  (one --batch worker per program, core/worker.h)
import sample_folders  # noqa: E402

SKIP = 77


def tie_scene():
    """64 x 64: a fan of triangles about a pixel centre, edges at 0, 45, 90 and 135 degrees and
    at slopes 1/2 and 2, each shared by two triangles of different colours; and a square whose
    sides lie on x = 8.375, x = 20.125, y = 30.625, y = 42.875; a 16-px line and point."""
    c = (24.5, 16.5)
    rim = [(c[0] + dx, c[1] + dy) for dx, dy in
           [(14, 0), (14, 7), (14, 14), (7, 14), (0, 14), (-7, 14), (-14, 14), (-14, 7),
            (-14, 0), (-14, -7), (-14, -14), (-7, -14), (0, -14), (7, -14), (14, -14),
            (14, -7)]]
    colours = [(1, 0.2, 0.1, 1), (0.1, 0.6, 1, 1), (1, 1, 0.3, 1), (0.3, 1, 0.4, 1)]
    prims = []
    for k in range(len(rim)):
        a, b = rim[k], rim[(k + 1) % len(rim)]
        prims.append({"type": "triangle", "color": list(colours[k % 4]),
                      "vertices": [[c[0], c[1], 0], [a[0], a[1], 0], [b[0], b[1], 0]]})
    x0, x1, y0, y1 = 8.375, 20.125, 30.625, 42.875
    prims.append({"type": "triangle", "color": [0.9, 0.9, 0.9, 1],
                  "vertices": [[x0, y0, 0], [x1, y0, 0], [x1, y1, 0]]})
    prims.append({"type": "triangle", "color": [0.5, 0.2, 0.8, 1],
                  "vertices": [[x0, y0, 0], [x1, y1, 0], [x0, y1, 0]]})
    # A line and a point whose edges pass through pixel centres, for the samples that draw
    # lines and points (16 px: inside texture_brush's checked range for its default brush).
    prims.append({"type": "line", "vertices": [[24.5, 52.5, 0], [56.5, 52.5, 0]], "width": 16,
                  "color": [1, 0.7, 0.2, 1]})
    prims.append({"type": "point", "position": [52.5, 20.5, 0], "size": 16,
                  "color": [0.4, 0.9, 1, 1]})
    return {"name": "ties", "width": 64, "height": 64, "background": [0, 0, 0, 1],
            "projection": {"ortho": [0, 64, 0, 64, -1, 1]}, "primitives": prims}


def run_case(binary, args):
    """(status, prediction or None, renderer, message)."""
    p = aa_worker.run([binary] + args + ["--check", "--json", "--repeat", "1"], timeout=600)
    lines = [l for l in p.stdout.strip().splitlines() if l.startswith("{")]
    res = json.loads(lines[-1]) if lines else {}
    message = " ".join(l for l in p.stderr.strip().splitlines()
                       if not l.startswith(("libEGL", "MESA")))
    verdict = res.get("prediction") or res.get("check")
    return p.returncode, verdict, res.get("renderer", ""), message


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--backend", required=True, choices=["osmesa", "egl"])
    ap.add_argument("--only", default="")
    ap.add_argument("--markdown", default="")
    a = ap.parse_args()
    driver = os.environ.get("GALLIUM_DRIVER", "default")
    passed = failed = skipped = 0
    rows = []
    with tempfile.TemporaryDirectory() as d:
        ties = os.path.join(d, "ties.json")
        with open(ties, "w") as f:
            json.dump(tie_scene(), f)
        for sample in sample_folders.names():
            binary = os.path.join(a.bin, sample)
            for case, extra in [("defaults", []), ("ties", ["--scene", ties])]:
                name = f"{sample} {case} ({driver}, {a.backend})"
                if a.only and not re.search(a.only, name):
                    continue
                if not os.path.exists(binary):
                    print(f"SKIP  {name}: not built")
                    skipped += 1
                    continue
                rc, pred, renderer, msg = run_case(binary, ["--backend", a.backend] + extra)
                if rc == 0 and driver != "default" and driver not in renderer:
                    # The driver must reach the run, through a worker too (aa_worker).
                    verdict = f"asked for {driver}, rendered by '{renderer}'"
                    print(f"FAIL  {name}: {verdict}")
                    failed += 1
                elif rc == 0 and pred is not None:
                    verdict = (f"predicted, {100 * pred['fraction_within']:.2f}% within"
                               if "fraction_within" in pred else
                               f"judged, edge RMSE {pred['edge_rmse']:.4f} <= {pred['bound']:.4f}")
                    print(f"PASS  {name}: {verdict} ({renderer})")
                    passed += 1
                elif rc == 0:
                    verdict = "exit 0 without a prediction: a --check that judged nothing"
                    print(f"FAIL  {name}: {verdict}")
                    failed += 1
                elif rc == SKIP and msg.startswith(f"SKIP: {sample}:"):
                    verdict = "SKIP: " + msg[len(f"SKIP: {sample}:"):].strip()
                    print(f"SKIP  {name}: {verdict}")
                    skipped += 1
                else:
                    verdict = f"exit {rc}: {msg[:300]}"
                    print(f"FAIL  {name}: {verdict}")
                    failed += 1
                rows.append(f"| `{sample}` | {case} | {driver} | {a.backend} | {verdict} |")
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write("\n".join(rows) + "\n")
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    if failed:
        return 1
    return SKIP if passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
