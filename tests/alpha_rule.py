#!/usr/bin/env python3
"""One alpha rule for every sample (README, "Output files"): a primitive's alpha is its fragments'
alpha, as in GL. A technique that blends the primitives it antialiases with coverage as alpha
(polygon_smooth's triangles, smooth_lines' and texture_brush's lines and points) multiplies the
coverage by that alpha; every other primitive is drawn unblended, its alpha only stored.

Each case draws one red primitive of alpha 0.5 that covers the middle of a black 32 x 32 window
and reads the red channel of the pixel at the centre from --out. Expected: 128 (0.5 blended over
black, RGBA8 rounding) or 255 (unblended), within one 8-bit step; and the sample's own --check,
which judges the image against the reference, must agree with it (exit 0).

Usage: alpha_rule.py --bin BUILD/bin [--backend osmesa|egl]
Prints one line per case and "N passed, M failed, K skipped"; exit 1 on a failure, 77 when every
case was skipped.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import image_pixels  # noqa: E402  reads PNGs with OpenImageIO

SKIP = 77
RED_HALF = (1.0, 0.0, 0.0, 0.5)


def scene(prims):
    return {"width": 32, "height": 32, "background": [0, 0, 0, 1],
            "projection": {"ortho": [0, 32, 0, 32, -1, 1]}, "primitives": prims}


TRIANGLE = scene([{"type": "triangle", "vertices": [[2, 2, 0], [30, 2, 0], [16, 30, 0]],
                   "color": list(RED_HALF)}])
# A wide horizontal line through the centre (12 px wide, so the centre pixel is interior).
LINE = scene([{"type": "line", "vertices": [[4, 16, 0], [28, 16, 0]], "width": 12,
               "color": list(RED_HALF)}])

# (sample, scene, extra args, expected red at the centre in 8-bit steps)
CASES = [
    ("polygon_smooth", TRIANGLE, [], 128),
    ("smooth_lines", LINE, [], 128),
    ("texture_brush", LINE, ["--brush-size", "32"], 128),
    ("accum_jitter", TRIANGLE, [], 255),
    ("overdraw", TRIANGLE, [], 255),
    ("multisample", TRIANGLE, [], 255),
    ("motion_blur", TRIANGLE, [], 255),
    # smooth_lines draws a scene's triangles first, opaque, as the book's depth-tested geometry.
    ("smooth_lines", TRIANGLE, [], 255),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--backend", default="egl")
    a = ap.parse_args()
    passed = failed = skipped = 0
    with tempfile.TemporaryDirectory() as d:
        for k, (prog, sc, extra, want) in enumerate(CASES):
            name = f"{prog} {sc['primitives'][0]['type']} alpha 0.5"
            exe = os.path.join(a.bin, prog)
            if not os.path.exists(exe):
                print(f"SKIP {name}: {prog} is not built")
                skipped += 1
                continue
            path = os.path.join(d, f"s{k}.json")
            with open(path, "w") as f:
                json.dump(sc, f)
            out = os.path.join(d, f"o{k}.png")
            r = subprocess.run([exe, "--backend", a.backend, "--scene", path, "--out", out,
                                "--check", "--json", "--repeat", "1"] + extra,
                               capture_output=True, text=True, timeout=300)
            if r.returncode == SKIP:
                print(f"SKIP {name}: {r.stdout.strip() or r.stderr.strip()}")
                skipped += 1
                continue
            if r.returncode != 0 or not os.path.exists(out):
                print(f"FAIL {name}: exit {r.returncode}: {r.stderr.strip()[:300]}")
                failed += 1
                continue
            px, _ = image_pixels.read_uint8(out)
            red = int(px[px.shape[0] // 2][px.shape[1] // 2][0])
            if abs(red - want) <= 1:  # one 8-bit step: the target's rounding
                print(f"PASS {name}: centre red {red} (expected {want})")
                passed += 1
            else:
                print(f"FAIL {name}: centre red {red}, expected {want} (README's alpha rule)")
                failed += 1
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    if failed:
        return 1
    return SKIP if passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
