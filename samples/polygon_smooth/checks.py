"""polygon_smooth's end-to-end checks (tests/test_samples.py calls checks(t) once per backend)."""
import os
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
STEP = 1.0 / 255


def scene(name):
    return os.path.join(HERE, name + ".json")


def model_case(t, name, args):
    """The shader path against the saturate model (reference/saturate.h: exact coverage, this
    order, this blend, RGBA8): <= 2/255 on >= 99% of pixels. Measured: 100% within
    2/255 on every scene here, both backends (README, "Check")."""
    res, why = t.run(["--coverage", "shader"] + args)
    if res is None:
        t.suite.skip(name, why)
        return None
    p = res["prediction"]
    ok = p["fraction_within"] >= 0.99
    t.suite.check(name, ok, f"{100 * p['fraction_within']:.2f}% within {p['tolerance']:.4f}, "
                            f"max {p['max_abs']:.4f}")
    return res


def checks(t):
    # The model predicts the shader path: built-in and sample scenes, both blends, unsorted,
    # depth-sorted and interpenetrating scenes.
    for label, args in [("perspective", []), ("wedges", ["--builtin", "wedges"]),
                        ("edge", ["--builtin", "edge"]),
                        ("mesh_small", ["--scene", scene("mesh_small")]),
                        ("seams", ["--scene", scene("seams")]),
                        ("depth", ["--scene", scene("depth")]),
                        ("interpenetrate", ["--scene", scene("interpenetrate")])]:
            for blend in ["saturate", "over"]:
                model_case(t, f"{label} {blend} vs saturate model", args + ["--blend", blend])
    model_case(t, "perspective unsorted vs saturate model", ["--unsorted"])

    # Non-overlapping meshes: saturate is exact up to rounding, edge RMSE <= 1/255
    # (measured 0.0017 at 128^2 and 1024^2).
    for name in ["mesh_small", "mesh"]:
        res = model_case(t, f"{name} vs saturate model", ["--scene", scene(name)])
        if res:
            e = res["metrics"]["edge"]["rmse"]
            t.suite.check(f"{name}: edge rmse vs exact <= 1/255", e <= STEP, f"edge rmse {e:.5f}")

    # Seams: a one-colour mesh on black. The shared edges are not edges of the exact image (one
    # colour), so they count as interior: saturate keeps them within 2/255 of the colour (two
    # alphas rounded by half a step each, two blends by half a step each); over leaks
    # C (1 - a1)(1 - a2), up to C/4 = 0.2 on an edge through a pixel's middle, more where three
    # meet (measured 0.27 here).
    sat, _ = t.run(["--coverage", "shader", "--scene", scene("seams")])
    over, why = t.run(["--coverage", "shader", "--scene", scene("seams"), "--blend", "over"])
    if sat is None or over is None:
        t.suite.skip("seams", why)
    else:
        s = sat["metrics"]["interior"]["max_abs"]
        o = over["metrics"]["interior"]["max_abs"]
        t.suite.check("seams: saturate closes shared edges", s <= 2 * STEP + 1e-6,
                      f"interior max {s:.5f}")
        t.suite.check("seams: over leaks the background", 0.15 <= o <= 0.45,
                      f"interior max {o:.4f} (expected C/4 = 0.2 .. 0.45)")

    # Unsorted: the back primitives take the pixels the front ones should own. Measured on
    # llvmpipe (perspective): rmse 0.0050 sorted, 0.0435 unsorted (8.6x); 3x leaves room.
    srt, _ = t.run(["--coverage", "shader"])
    uns, why = t.run(["--coverage", "shader", "--unsorted"])
    if srt is None or uns is None:
        t.suite.skip("unsorted", why)
    else:
        a, b = srt["metrics"]["all"]["rmse"], uns["metrics"]["all"]["rmse"]
        t.suite.check("unsorted is much worse than sorted", b > 3 * a,
                      f"rmse sorted {a:.4f}, unsorted {b:.4f}")

    # auto: the driver only where the probe measures fractional coverage, reported.
    res, why = t.run([])
    if res is None:
        t.suite.skip("auto", why)
    else:
        st = res["settings"]
        partial = st["driver_probe"]["partial_pixels"]
        want = "driver" if partial > 0 else "shader"
        t.suite.check("auto picks by the probe", st["coverage_used"] == want,
                      f"probe {partial} partial pixels -> {st['coverage_used']}")
        # driver: a SKIP with the probe's reason where the driver ignores GL_POLYGON_SMOOTH.
        p = subprocess.run([t.binary, "--backend", t.backend, "--coverage", "driver", "--json",
                            "--repeat", "1"], capture_output=True, text=True)
        if partial == 0:
            t.suite.check("driver: SKIP with the probe's reason",
                          p.returncode == 77 and "GL_POLYGON_SMOOTH" in p.stderr,
                          f"exit {p.returncode}: {p.stderr.strip()}")
        else:
            t.suite.check("driver: runs where the probe sees coverage", p.returncode == 0,
                          f"exit {p.returncode}")

    # The outlined variant runs and shows its mismatch: the 1-pixel lines centred on the edges
    # widen every polygon by half a pixel and are drawn over everything (measured edge RMSE
    # 0.26 on perspective against saturate's 0.018).
    o, why = t.run(["--outline"])
    if o is None or srt is None:
        t.suite.skip("outline", why)
    else:
        e, es = o["metrics"]["edge"]["rmse"], srt["metrics"]["edge"]["rmse"]
        t.suite.check("outline: its mismatch is measured", e > 2 * es,
                      f"edge rmse outlined {e:.4f}, saturate {es:.4f}")

    # A scene that cannot be sorted: one line naming the cycle, exit 2, nothing written.
    out = os.path.join(HERE, "cyclic_should_not_exist.png")
    p = subprocess.run([t.binary, "--backend", t.backend, "--scene", scene("cyclic"), "--out",
                        out], capture_output=True, text=True)
    lines = p.stderr.strip().splitlines()
    t.suite.check("cyclic overlap: one-line error, exit 2",
                  p.returncode == 2 and len(lines) == 1 and "cyclic overlap" in lines[0]
                  and not os.path.exists(out), f"exit {p.returncode}: {p.stderr.strip()}")

    msaa_path(t)


def msaa_path(t):
    """--coverage msaa (the coverage mask as alpha, k/N of the driver's samples): its edge RMSE
    against the exact image must lie strictly between one aliased sample's and 16 accumulated
    passes', on the seams mesh, the depth scene and the default. Measured on llvmpipe
    (4 samples): seams 0.1717 > 0.0431 > 0.0307, depth 0.1123 > 0.0401 > 0.0114, and on the
    one-colour seams mesh no seam: interior pixels within 2/255 of the colour, as with exact
    coverage, because shared edges split the samples exactly."""
    for name, args in [("seams", ["--scene", scene("seams")]), ("depth", ["--scene", scene("depth")]),
                       ("perspective", [])]:
        m = t.between_one_and_sixteen(f"msaa coverage {name}: between 1 sample and 16 passes",
                                      args, ["--coverage", "msaa"])
        if m is None:
            continue
        if name == "seams":
            interior = m["metrics"]["interior"]["max_abs"]
            t.suite.check("msaa coverage seams: no seam", interior <= 2 * STEP,
                          f"interior max error {interior:.4f}")
