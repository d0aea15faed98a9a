#!/usr/bin/python3
"""Writes smooth_lines' layouts (the --layout scenes) as scene files, scenes/<layout>.json.
Deterministic: run again to regenerate them. Scenes in pixel units (glOrtho(0, w, 0, h, -1, 1));
every coordinate is written with the digits that read back as the same double (Python's repr),
so the files draw what the arithmetic below computes, bit for bit.
  grid       widths 0.5-8 px x angles 0-90 degrees in 5-degree steps, each line alone in its
             26-px cell (16 px long), and a row of points 0.5-8 px
  lines      the grid without the points and the 0.5-px row, which drivers may not smooth
             (llvmpipe: smooth widths from 1 px, hard-edged points): the driver line check's scene
  fan        120 lines of 1 px from one point (the book's "many lines close together"): moire
  crossings  opaque squares and crossing lines under the depth test
  roping     long slanted lines, each alone: roping
"""
import json
import math
import os

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenes")
WHITE, BACKGROUND = [1, 1, 1, 1], [0.1, 0.1, 0.1, 1]


def scene(name, w, h, prims, background=BACKGROUND, depth_test=False):
    s = {"name": name, "width": w, "height": h, "background": background,
         "projection": {"ortho": [0, w, 0, h, -1, 1]}}
    if depth_test:
        s["depth_test"] = True
    s["primitives"] = prims
    return s


def line(a, b, width, color, z=0):
    return {"type": "line", "vertices": [[a[0], a[1], z], [b[0], b[1], z]], "width": width,
            "color": color}


def point(c, size, color):
    return {"type": "point", "position": [c[0], c[1], 0], "size": size, "color": color}


WIDTHS = [0.5, 1, 1.5, 2, 3, 4, 6, 8]
ANGLE_STEP, CELL, LENGTH = 5, 26, 16


def grid(lines_only=False):
    columns, rows = 90 // ANGLE_STEP + 1, len(WIDTHS) + 1
    prims = []
    for r in range(1 if lines_only else 0, len(WIDTHS)):
        for c in range(columns):
            # Off the pixel grid by a non-dyadic amount: no line is aligned by accident.
            centre = ((c + 0.5) * CELL + 0.17, (r + 1.5) * CELL + 0.29)
            t = c * ANGLE_STEP * math.pi / 180
            d = (0.5 * LENGTH * math.cos(t), 0.5 * LENGTH * math.sin(t))
            prims.append(line((centre[0] - d[0], centre[1] - d[1]),
                              (centre[0] + d[0], centre[1] + d[1]), WIDTHS[r], WHITE))
    if not lines_only:
        for k in range(len(WIDTHS)):
            prims.append(point(((2 * k + 1.5) * CELL + 0.21, 0.5 * CELL + 0.33), WIDTHS[k], WHITE))
    return scene("smooth_lines_only" if lines_only else "smooth_grid", columns * CELL,
                 rows * CELL, prims)


def fan():
    n, o = 120, (2.3, 2.7)
    prims = []
    for k in range(n):
        t = (k + 0.5) / n * 0.5 * math.pi
        prims.append(line(o, (o[0] + 250.0 * math.cos(t), o[1] + 250.0 * math.sin(t)), 1, WHITE))
    return scene("smooth_fan", 256, 256, prims, background=[0, 0, 0, 1])


def crossings():
    grey = [0.45, 0.45, 0.5, 1]
    prims = [{"type": "triangle", "vertices": [[120, 20, 0.5], [176, 20, 0.5], [176, 108, 0.5]],
              "color": grey},
             {"type": "triangle", "vertices": [[120, 20, 0.5], [176, 108, 0.5], [120, 108, 0.5]],
              "color": grey}]
    colours = [[1, 0.9, 0.3, 1], [0.3, 0.9, 1, 1], [1, 0.4, 0.6, 1]]
    for k in range(12):
        y = 10 + k * 9.3
        z = 0.9 if k % 3 == 2 else 0  # every third line in front of the square
        prims.append(line((6, y), (186, 128 - y), 1.0 + 0.5 * (k % 4), colours[k % 3], z))
    for k in range(6):
        prims.append(line((10.0 + 18 * k, 4), (30.0 + 18 * k, 124), 2, WHITE))
    return scene("smooth_crossings", 192, 128, prims, depth_test=True)


def roping():
    prims = []
    for r, degrees in enumerate([3, 7, 12, 18, 24, 30]):
        for c in range(2):
            t = degrees * math.pi / 180
            a = (c * 128 + 10.37, r * 56 + 3.21)
            prims.append(line(a, (a[0] + 100.0 * math.cos(t), a[1] + 100.0 * math.sin(t)),
                              c + 1, WHITE))
    return scene("smooth_roping", 256, 336, prims, background=[0, 0, 0, 1])


def dump(s):
    """One key a line, one primitive a line."""
    head = [f" {json.dumps(k)}: {json.dumps(v)}" for k, v in s.items() if k != "primitives"]
    prims = ",\n".join("  " + json.dumps(p) for p in s["primitives"])
    return "{\n" + ",\n".join(head) + ',\n "primitives": [\n' + prims + "\n ]\n}\n"


def main():
    os.makedirs(HERE, exist_ok=True)
    for name, s in [("grid", grid()), ("lines", grid(True)), ("fan", fan()),
                    ("crossings", crossings()), ("roping", roping())]:
        with open(os.path.join(HERE, name + ".json"), "w") as f:
            f.write(dump(s))


if __name__ == "__main__":
    main()
