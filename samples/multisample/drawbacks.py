"""The drawback of full-scene antialiasing on pixel-aligned content (book 10.2.4).

Text drawn as bitmaps of whole pixels, 1-pixel lines and UI boxes are made to be crisp: every
pixel fully on or fully off. Full-scene antialiasing treats them like any geometry, so where
such content sits at a fraction of a pixel, or is jittered, its pixels turn grey, and as it
moves across the screen in 1/8-pixel steps it goes from crisp to smeared and back: blotchy.
Drawn without antialiasing (the book's fix: after the antialiased pass, unjittered) it stays
crisp and moves in whole-pixel jumps instead.

Each step s = 0..7 is a scene whose text and box sit s/8 px right of the pixel grid; the
measures, per step and per method:
  crispness  mean of |2v - 1| over the pixels the content touches (v > 0): 1 when every
             touched pixel is fully on, 0 when all are half grey
  intensity  the content's summed value / its lit area in pixels: 1 when no light is lost
  position   the text's centroid x, in pixels (the caller subtracts step 0's and s/8: how far
             the drawn text is from where it should be)
Used by checks.py (asserting the page's claims) and by scripts/figures.py (the page's table and
strip of frames).
"""
import json
import os

import numpy as np

import image_pixels  # scripts/ (the callers put it on the path)

# 5 x 7 bitmaps, top row first.
GLYPHS = {
    "A": [".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"],
    "E": ["#####", "#....", "#....", "####.", "#....", "#....", "#####"],
    "4": ["...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."],
}
TEXT = "AE4"
WIDTH, HEIGHT = 48, 14
TEXT_X, TEXT_Y = 3, 4          # the first glyph's bottom-left pixel at step 0
BOX = (25, 2, 45, 12)          # a 1-px UI frame: x0, y0, x1, y1 (outer edges, pixels)
STEPS = 8

# The methods compared, as (program, arguments): the same scene, no AA, 4x MSAA, 8 jittered
# passes of the book's pattern.
METHODS = [
    ("aliased (drawn unjittered)", "multisample", ["--samples", "1"]),
    ("4x MSAA", "multisample", ["--samples", "4"]),
    ("accumulation, book 8", "accum_jitter", ["--pattern", "book", "--samples", "8",
                                              "--accum", "fbo"]),
]


def quad(x0, y0, x1, y1, color=(1.0, 1.0, 1.0, 1.0)):
    c = list(color)
    return [{"type": "triangle", "color": c, "vertices": [[x0, y0, 0], [x1, y0, 0], [x1, y1, 0]]},
            {"type": "triangle", "color": c, "vertices": [[x0, y0, 0], [x1, y1, 0], [x0, y1, 0]]}]


def scene(step):
    """The text and the box moved step/8 px to the right, white on black, pixel-sized quads."""
    dx = step / STEPS
    prims = []
    for g, ch in enumerate(TEXT):
        for row, bits in enumerate(GLYPHS[ch]):
            for col, bit in enumerate(bits):
                if bit == "#":
                    x = TEXT_X + 6 * g + col + dx
                    y = TEXT_Y + 6 - row
                    prims += quad(x, y, x + 1, y + 1)
    x0, y0, x1, y1 = BOX
    for a, b, c, d in [(x0, y0, x1, y0 + 1), (x0, y1 - 1, x1, y1), (x0, y0, x0 + 1, y1),
                       (x1 - 1, y0, x1, y1)]:
        prims += quad(a + dx, b, c + dx, d)
    return {"name": f"pixel_text_step{step}", "width": WIDTH, "height": HEIGHT,
            "background": [0, 0, 0, 1], "projection": {"ortho": [0, WIDTH, 0, HEIGHT, -1, 1]},
            "primitives": prims}


def lit_area(part):
    if part == "text":
        return sum(bits.count("#") for ch in TEXT for bits in GLYPHS[ch])
    x0, y0, x1, y1 = BOX
    return 2 * (x1 - x0) + 2 * (y1 - y0) - 4


def columns(part):
    """The image columns (file x) and rows (file y, top first) that hold `part` at any step."""
    if part == "text":
        xs = range(TEXT_X, TEXT_X + 6 * len(TEXT) + 1)
        ys = range(HEIGHT - (TEXT_Y + 7), HEIGHT - TEXT_Y)
    else:
        xs = range(BOX[0], BOX[2] + 1)
        ys = range(HEIGHT - BOX[3], HEIGHT - BOX[1])
    return xs, ys


def measure(png):
    """{part: (crispness, intensity, centroid x)} of one rendered step."""
    px = image_pixels.read_uint8(png)[0][:, :, 0].astype(float) / 255.0
    out = {}
    for part in ("text", "box"):
        xs, ys = columns(part)
        v = px[ys.start:ys.stop, xs.start:xs.stop]
        touched = v[v > 0.5 / 255]
        crisp = float(abs(2 * touched - 1).mean()) if touched.size else 1.0
        cx = float((v.sum(axis=0) * (np.arange(v.shape[1]) + 0.5)).sum() / v.sum())
        out[part] = (crisp, float(v.sum()) / lit_area(part), cx)
    return out


def study(run, tmp):
    """run(program, args) -> result dict or None (skipped). Returns
    {method: {"steps": [{part: (crispness, intensity)}], "pngs": [path]}} for the methods that ran."""
    results = {}
    for step in range(STEPS):
        path = os.path.join(tmp, f"pixel_text_{step}.json")
        with open(path, "w") as f:
            json.dump(scene(step), f)
    for label, program, args in METHODS:
        steps, pngs = [], []
        for step in range(STEPS):
            png = os.path.join(tmp, f"{program}_{args[1]}_{step}.png")
            res = run(program, ["--scene", os.path.join(tmp, f"pixel_text_{step}.json"),
                                "--out", png] + args)
            if res is None:
                break
            steps.append(measure(png))
            pngs.append(png)
        else:
            results[label] = {"steps": steps, "pngs": pngs}
    return results


def spread(steps, part, k):
    vals = [s[part][k] for s in steps]
    return min(vals), max(vals)


def position_errors(steps, part="text"):
    """Per step: centroid moved since step 0, minus the s/8 px it should have moved."""
    return [st[part][2] - steps[0][part][2] - s / STEPS for s, st in enumerate(steps)]
