#!/usr/bin/python3
"""Writes polygon_smooth's scene files (deterministic; run again to regenerate them):
  mesh.json          1024^2, a 32 x 32 grid of jittered cells, two triangles each, every
                     triangle its own colour: 2048 triangles that share edges and never overlap
  mesh_small.json    the same at 128^2 with 8 x 8 cells (tests, figures)
  seams.json         128^2, 8 x 8 cells in ONE colour on black: the seam study
  depth.json         depth-tested overlapping triangles in a shuffled file order (sortable)
  interpenetrate.json two depth-tested triangles that pierce each other
  cyclic.json        three depth-tested sticks each over the next: no front-to-back order
"""
import json
import math
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))


def r(v):
    return round(v, 4)


def tri(a, b, c, colour):
    return {"type": "triangle", "color": [r(x) for x in colour],
            "vertices": [[r(p[0]), r(p[1]), r(p[2] if len(p) > 2 else 0.0)] for p in (a, b, c)]}


def scene(name, w, h, prims, background=(0.05, 0.05, 0.05, 1.0), depth_test=False):
    s = {"name": name, "width": w, "height": h, "background": list(background),
         "projection": {"ortho": [0.0, float(w), 0.0, float(h), -1.0, 1.0]},
         "primitives": prims}
    if depth_test:
        s["depth_test"] = True
    return s


def mesh(w, cells, seed, one_colour=None):
    rng = random.Random(seed)
    lo, hi = 0.05 * w + 0.37, 0.95 * w - 0.21  # the outline off the pixel grid
    step = (hi - lo) / cells
    v = {}
    for j in range(cells + 1):
        for i in range(cells + 1):
            x, y = lo + i * step, lo + j * step
            if 0 < i < cells:
                x += rng.uniform(-0.3, 0.3) * step
            if 0 < j < cells:
                y += rng.uniform(-0.3, 0.3) * step
            v[i, j] = (x, y)
    prims = []
    for j in range(cells):
        for i in range(cells):
            a, b, c, d = v[i, j], v[i + 1, j], v[i + 1, j + 1], v[i, j + 1]
            for t in ((a, b, c), (a, c, d)):
                col = one_colour or (0.2 + 0.8 * rng.random(), 0.2 + 0.8 * rng.random(),
                                     0.2 + 0.8 * rng.random(), 1.0)
                prims.append(tri(*t, col))
    return prims


def write(name, s):
    with open(os.path.join(HERE, name + ".json"), "w") as f:
        f.write("{\n")
        keys = [k for k in s if k != "primitives"]
        for k in keys:
            f.write(f' "{k}": {json.dumps(s[k])},\n')
        f.write(' "primitives": [\n')
        f.write(",\n".join("  " + json.dumps(p, separators=(",", ":")) for p in s["primitives"]))
        f.write("\n ]\n}\n")


def main():
    write("mesh", scene("mesh", 1024, 1024, mesh(1024, 32, 1)))
    write("mesh_small", scene("mesh_small", 128, 128, mesh(128, 8, 2)))
    write("seams", scene("seams", 128, 128, mesh(128, 8, 3, (0.8, 0.6, 0.4, 1.0)),
                         background=(0.0, 0.0, 0.0, 1.0)))
    # Depth: eight triangles at depths -0.8..0.8 (larger z nearer: glOrtho), shuffled.
    rng = random.Random(4)
    prims = []
    for k in range(8):
        cx, cy, z = 20 + 11 * k + rng.uniform(-3, 3), 30 + rng.uniform(0, 40), -0.8 + 0.2 * k
        col = (0.3 + 0.7 * rng.random(), 0.3 + 0.7 * rng.random(), 0.3 + 0.7 * rng.random(), 1)
        pts = [(cx + 26 * math.cos(a), cy + 26 * math.sin(a), z)
               for a in (rng.uniform(0, 2.1), rng.uniform(2.1, 4.2), rng.uniform(4.2, 6.28))]
        prims.append(tri(*pts, col))
    rng.shuffle(prims)
    write("depth", scene("depth", 128, 96, prims, depth_test=True))
    # Interpenetration: A leans from far (left) to near (right), B the other way.
    write("interpenetrate", scene("interpenetrate", 128, 96, [
        tri((10.3, 10.2, -0.8), (118.6, 20.4, 0.8), (60.1, 88.7, 0.0), (0.9, 0.3, 0.2, 1)),
        tri((12.2, 80.1, 0.8), (117.4, 70.6, -0.8), (58.3, 6.1, 0.0), (0.2, 0.5, 0.9, 1)),
    ], depth_test=True))
    # Cycle: three sticks round a triangle, each near at its start and far at its tip, and each
    # start lying over the previous stick's tip.
    corners = [(20.0, 20.0), (80.0, 20.0), (50.0, 75.0)]
    sticks = []
    for k in range(3):
        p, q = corners[k], corners[(k + 1) % 3]
        d = (q[0] - p[0], q[1] - p[1])
        n = math.hypot(*d)
        u = (d[0] / n, d[1] / n)
        s0 = (p[0] - 12 * u[0], p[1] - 12 * u[1])
        tip = (q[0] + 12 * u[0], q[1] + 12 * u[1])
        nrm = (-u[1] * 5, u[0] * 5)
        sticks.append(tri((s0[0] + nrm[0], s0[1] + nrm[1], 0.6),
                          (s0[0] - nrm[0], s0[1] - nrm[1], 0.6),
                          (tip[0], tip[1], -0.6), (0.3 + 0.3 * k, 0.9 - 0.3 * k, 0.5, 1)))
    write("cyclic", scene("cyclic", 100, 96, sticks, depth_test=True))


if __name__ == "__main__":
    main()
