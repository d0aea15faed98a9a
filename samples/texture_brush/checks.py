"""texture_brush's end-to-end checks (tests/test_samples.py calls checks(t) once per backend)."""
import json
import os
import sys
import tempfile

import numpy as np

import image_pixels  # scripts/ (tests/test_samples.py puts it on the path): reads PNGs with OIIO

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import disparity  # noqa: E402  (this folder: the 10.5 study, shared with scripts/figures.py)


def study(t):
    """texture_brush_study beside the sample: the same flags, each primitive also drawn alone."""
    return t.sibling(disparity.PROGRAM)


def matched_coverage(t):
    """Each point and line drawn alone sums to pi r^2 and width x length within 3%,
    sizes 1-64 px, at the matched brush size (T = 2 x size), trilinear; and --check holds there
    (edge RMSE bound and the sums) from 2 px, brushes of 4 texels: a 2-texel brush is too small
    to hold a filtered edge)."""
    for size in [1, 2, 4, 8, 16, 32, 64]:
        check = size >= 2
        name = f"matched brush {2 * size} texels, {size} px: summed coverage" + \
            (" and --check" if check else "")
        res, why = (t if check else study(t)).run(["--layout", "sizes", "--brush-size",
                                                   str(2 * size)] + (["--check"] if check else []))
        if res is None:
            t.suite.skip(name, why)
            continue
        worst = {}
        for p in res["per_primitive"]:
            r = abs(p["gl_coverage"] / p["ideal_area"] - 1)
            worst[p["type"]] = max(worst.get(p["type"], 0), r)
        c = res["check"]
        t.suite.check(name, (c["pass"] or not check) and max(worst.values()) <= 0.03,
                      f"worst point {100 * worst['point']:.2f}%, line {100 * worst['line']:.2f}% "
                      f"(bound 3%), edge rmse {c['edge_rmse']:.4f} (bound {c['bound']:.3f})")


def pipelines_agree(t, tmp):
    """glTexEnv(GL_MODULATE) with client arrays and the GLSL program are the same technique:
    the same bytes, or at most one 8-bit step apart, on every layout."""
    for layout in ["grid", "shapes"]:
        outs = {}
        for pipeline in ["fixed", "shader"]:
            png = os.path.join(tmp, f"pipe_{layout}_{pipeline}.png")
            res, why = t.run(["--layout", layout, "--pipeline", pipeline, "--out", png])
            if res is None:
                t.suite.skip(f"pipelines agree, {layout}", why)
                return
            outs[pipeline] = image_pixels.read_uint8(png)[0].astype(int)
        d = int(np.abs(outs["fixed"] - outs["shader"]).max())
        t.suite.check(f"fixed and shader pipelines agree, {layout}", d <= 1, f"max {d}/255")


def write_scene(path, scene):
    with open(path, "w") as f:
        json.dump(scene, f)


def symmetry(t, tmp):
    """A scene, its mirror image (x -> W - x) and its quarter turn ((x, y) -> (H - y, x)) give
    mirrored and turned images: the brushes are symmetric and so is their sampling. Measured
    0 on llvmpipe; bound 2/255 (float texture coordinates may round differently elsewhere)."""
    w, h = 96, 64
    prims = []
    for k, (x, y, s) in enumerate([(20.3, 20.6, 9), (50.7, 41.2, 5), (75.1, 16.9, 14)]):
        prims.append({"type": "point", "size": s, "position": [x, y, 0],
                      "color": [1, 0.8 - 0.2 * k, 0.3, 1]})
    for k, (a, b, wd, cap) in enumerate([((8.4, 50.2), (40.9, 58.7), 3, "round"),
                                         ((60.3, 30.1), (88.2, 55.6), 6, "square"),
                                         ((30.6, 6.3), (70.2, 9.8), 2, "butt")]):
        prims.append({"type": "line", "width": wd, "caps": cap,
                      "vertices": [[a[0], a[1], 0], [b[0], b[1], 0]], "color": [0.3, 0.9, 1, 1]})

    def scene(width, height, f):
        out = []
        for p in prims:
            q = dict(p)
            if "position" in p:
                q["position"] = [*f(*p["position"][:2]), 0]
            else:
                q["vertices"] = [[*f(v[0], v[1]), 0] for v in p["vertices"]]
            out.append(q)
        return {"width": width, "height": height, "background": [0.1, 0.1, 0.1, 1],
                "projection": {"ortho": [0, width, 0, height, -1, 1]},
                "primitives": out}

    variants = {"base": scene(w, h, lambda x, y: (x, y)),
                "mirror": scene(w, h, lambda x, y: (w - x, y)),
                "turn": scene(h, w, lambda x, y: (h - y, x))}
    images = {}
    for name, sc in variants.items():
        path = os.path.join(tmp, f"sym_{name}.json")
        write_scene(path, sc)
        png = os.path.join(tmp, f"sym_{name}.png")
        res, why = t.run(["--scene", path, "--brush-size", "32", "--out", png])
        if res is None:
            t.suite.skip("symmetry", why)
            return
        images[name] = image_pixels.read_uint8(png)[0].astype(int)
    base = images["base"]  # top row first
    mirrored = images["mirror"][:, ::-1]
    # The turn takes pixel (x, y) to (H-1-y, x): the base's file row r, column c is the turned
    # file's row W-1-c, column r, which is np.rot90(turned, -1)[r][c].
    turned = np.rot90(images["turn"], k=-1)
    for name, im in [("mirror", mirrored), ("quarter turn", turned)]:
        if im.shape != base.shape:
            t.suite.check(f"symmetry: {name}", False, f"shapes {im.shape} vs {base.shape}")
            continue
        d = int(np.abs(im - base).max())
        t.suite.check(f"symmetry: {name}", d <= 2, f"max {d}/255 (bound 2)")


def soft_points(t):
    """Soft edges where the driver's GL_POINT_SMOOTH has none (llvmpipe: hard-edged points, the
    caps probe): every brush point of 2 px and more has partially covered pixels."""
    res, why = study(t).run(["--layout", "sizes", "--screen-size", "8", "--brush-size", "16"])
    if res is None:
        t.suite.skip("soft points", why)
        return
    partial = [p["partial_pixels"] for p in res["per_primitive"] if p["type"] == "point"]
    driver = res["brush"]["driver_point_smooth_fractional"]
    # An 8-px disc's rim crosses ~2 pi r = 25 pixels; the box-filtered brush gives each a
    # fraction (measured 28-32): at least 20.
    t.suite.check("brush points have soft edges", min(partial) >= 20,
                  f"partial pixels per 8-px point {partial}; the driver's smooth points "
                  f"{'are' if driver else 'are not'} fractional")


def disparity_claims(t):
    """The book's condition (disparity.py): error grows as the screen size leaves the brush's
    matched size without mipmaps; mipmaps bound it when minifying; nothing helps magnifying."""
    T = 64
    runs = {}
    for f, m in [("linear", "off"), ("trilinear", "on")]:
        for s in [4, 8, 16, 32, 64]:
            r = disparity.measure(lambda a: study(t).run(a)[0], T, s, f, m)
            if r is None:
                t.suite.skip("disparity", "a run was skipped")
                return
            runs[(f, s)] = r
    lin = [runs[("linear", s)]["edge"] for s in [32, 16, 8, 4]]
    tri = [runs[("trilinear", s)]["edge"] for s in [32, 16, 8, 4]]
    # Measured (llvmpipe): linear without mipmaps 0.048 matched, 0.098, 0.160, 0.168 at 2x, 4x
    # and 8x minification; trilinear 0.048, 0.048, 0.044, 0.042.
    t.suite.check("without mipmaps the error grows with minification",
                  lin[0] < lin[1] < lin[2] <= lin[3] and lin[3] > 3 * lin[0],
                  " ".join(f"{e:.3f}" for e in lin))
    t.suite.check("mipmaps bound it (trilinear within 0.065 down to 8x minification)",
                  max(tri) <= 0.065, " ".join(f"{e:.3f}" for e in tri))
    mag = runs[("trilinear", 64)]["edge"]
    # Magnified 2x: measured 0.145 with either filter, three times the matched error.
    t.suite.check("magnifying blurs: mipmaps do not help", mag > 2 * tri[0],
                  f"2x magnified {mag:.3f}, matched {tri[0]:.3f}")
    sums = runs[("linear", 4)]["sum"], runs[("trilinear", 4)]["sum"]
    # Minified 8x without mipmaps the texture is undersampled and coverage is lost or gained
    # (measured 6.6%); trilinear keeps it (0.2%).
    t.suite.check("undersampled brushes lose coverage, mipmapped ones keep it",
                  sums[0] > 0.03 and sums[1] <= 0.03,
                  f"worst summed coverage {100 * sums[0]:.1f}% (linear), "
                  f"{100 * sums[1]:.2f}% (trilinear)")


def supersampling(t, tmp):
    """A point's matched error depends on where its centre falls: the brush's texels sit on
    the pixels (exact up to 8 bits) or between them (linear interpolation blurs most). The
    supersampled brush (filtered with the pixel's box, sampled every half pixel) halves that
    worst case: measured 0.128 -> 0.067 (8-px point, 16 vs 32 texels)."""
    worst = {}
    for k in [1, 2]:
        errs = []
        for d in [0.0, 0.25, 0.5]:
            path = os.path.join(tmp, f"offset_{d}.json")
            write_scene(path, {"width": 32, "height": 32, "background": [0, 0, 0, 1],
                               "projection": {"ortho": [0, 32, 0, 32, -1, 1]},
                               "primitives": [{"type": "point", "position": [16 + d, 16 + d, 0],
                                               "size": 8, "color": [1, 1, 1, 1]}]})
            r, why = t.run(["--scene", path, "--brush-size", str(16 * k), "--supersample",
                            str(k)])
            if r is None:
                t.suite.skip("supersampling", why)
                return
            errs.append(r["metrics"]["edge"]["rmse"])
        worst[k] = errs
    # 0.7: the measured ratio is 0.52; 0.005: the aligned offset measures 0.0012 (8-bit texels).
    t.suite.check("supersampled brushes halve the worst offset's error",
                  max(worst[2]) < 0.7 * max(worst[1]) and min(worst[1]) < 0.005,
                  f"edge rmse at offsets 0, 1/4, 1/2 px: {' '.join(f'{e:.4f}' for e in worst[1])}"
                  f" (16 texels), {' '.join(f'{e:.4f}' for e in worst[2])} (32, supersampled)")


def caps(t):
    """Butt, square and round caps against the reference's capped lines (the grid layout)."""
    res, why = study(t).run(["--layout", "grid", "--brush-size", "16"])
    if res is None:
        t.suite.skip("caps", why)
        return
    worst = {}
    for p in res["per_primitive"]:
        if p["type"] == "line" and p["size"] >= 4:
            r = abs(p["gl_coverage"] / p["ideal_area"] - 1)
            worst[p["caps"]] = max(worst.get(p["caps"], 0), r)
    # Lines of 4 and 8 px with a 16-texel brush (matched at 8): measured at most 2.2% for every
    # cap kind.
    t.suite.check("butt, square and round caps sum to their exact areas (4-8 px)",
                  len(worst) == 3 and max(worst.values()) <= 0.03,
                  ", ".join(f"{k} {100 * v:.2f}%" for k, v in sorted(worst.items())))


def order(t, tmp):
    """add is the same image in either draw order."""
    outs = {}
    for rev in [False, True]:
        png = os.path.join(tmp, f"order_{rev}.png")
        res, why = t.run(["--layout", "grid", "--blend", "add", "--out", png] +
                         (["--reverse"] if rev else []))
        if res is None:
            t.suite.skip("add order", why)
            return
        outs[rev] = image_pixels.read_uint8(png)[0].astype(int)
    d = int(np.abs(outs[False] - outs[True]).max())
    # Additive blending commutes up to the 8-bit clamp and rounding of each step: measured 0.
    t.suite.check("add: either draw order, the same image", d <= 1, f"max {d}/255")


def checks(t):
    matched_coverage(t)
    soft_points(t)
    disparity_claims(t)
    caps(t)
    with tempfile.TemporaryDirectory(prefix="aa-brush-") as tmp:
        pipelines_agree(t, tmp)
        symmetry(t, tmp)
        order(t, tmp)
        supersampling(t, tmp)
