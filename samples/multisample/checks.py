"""multisample's end-to-end checks (tests/test_samples.py calls checks(t) once per backend)."""
import os
import sys
import tempfile

import image_pixels  # scripts/ (tests/test_samples.py puts it on the path): reads PNGs with OIIO

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import drawbacks  # noqa: E402  (this folder: the 10.2.4 study, shared with scripts/figures.py)

SCENES = ["perspective", "wedges", "edge"]


def granted(res):
    return res["settings"]["samples_granted"]


def prediction(t, name, args):
    """GL against the emulation at the driver's own positions (geometry fixed, equal weights):
    <= 2/255 on >= 99% of pixels (as tests/test_samples.py), and no pixel off by more
    than two samples of full contrast (2/N of the GRANTED count N) plus those two steps."""
    res, why = t.run(args)
    if res is None:
        t.suite.skip(name, why)
        return None
    n = granted(res)
    p = res["prediction"]
    bound = 2.0 / n + 2.0 / 255
    ok = p["fraction_within"] >= 0.99 and p["max_abs"] <= bound
    t.suite.check(name, ok, f"{n} granted, {100 * p['fraction_within']:.2f}% within "
                            f"{p['tolerance']:.4f}, max {p['max_abs']:.4f} (bound {bound:.4f})")
    return res


def levels_case(t, n):
    """The slowly leaning edge of slow_edge.json passes each sample of a pixel on its own, so
    white on black must come out in exactly N + 1 levels k/N (N granted), all of them present.
    (True for positions with N distinct x, as the driver's 4 are; an aliased render gives 2.)"""
    name = f"slow edge, samples {n}: N+1 levels"
    with tempfile.TemporaryDirectory(prefix="aa-multisample-") as tmp:
        png = os.path.join(tmp, "edge.png")
        res, why = t.run(["--scene", os.path.join(HERE, "slow_edge.json"), "--samples", str(n),
                          "--out", png])
        if res is None:
            t.suite.skip(name, why)
            return
        levels = sorted({int(v) for v in set(image_pixels.read_uint8(png)[0][:, :, 0].flat)})
    g = granted(res)
    want = [round(255 * k / g) for k in range(g + 1)]
    t.suite.check(name, levels == want, f"{g} granted: levels {levels} (want {want})")


def checks(t):
    # Asked and granted: the positions reported are the granted count's, inside the pixel.
    res, why = t.run(["--samples", "4"])
    if res is None:
        t.suite.skip("positions", why)
    else:
        s = res["settings"]
        pos = s["sample_positions"]
        ok = (s["samples_asked"] == 4 and len(pos) == s["samples_granted"] >= 2 and
              all(0 <= x < 1 and 0 <= y < 1 for x, y in pos) and
              len({tuple(p) for p in pos}) == len(pos) and res["samples"] == len(pos))
        t.suite.check("positions", ok, f"asked 4, granted {s['samples_granted']}: {pos}")

    # Prediction: every asked count up to GL_MAX_SAMPLES (llvmpipe: 4, and it grants 4 for 2),
    # ortho and the non-square perspective frustum; 1 = single-sampled at the pixel centres.
    caps, why = t.run(["--caps"])
    limit = caps["max_samples"] if caps else 1
    for scene in SCENES:
        for n in [c for c in [1, 2, 4, 8, 16] if c <= max(limit, 1)]:
            prediction(t, f"{scene} samples {n} vs emulation", ["--builtin", scene,
                                                                "--samples", str(n)])

    # Against the exact reference: strictly between one sample and accum_jitter's 16 passes
    # (the book's 16-sample pattern) on the same scene. Edge RMSE, as accum_jitter's checks.
    accum = t.sibling("accum_jitter")
    for scene in SCENES:
        t.between_one_and_sixteen(f"between 1 and 16 {scene}", ["--builtin", scene],
                                  ["--samples", "4"])

    # A count above GL_MAX_SAMPLES is a capability the driver lacks: SKIP (77), one line that
    # names the flag and the limit (tests/bad_input.py holds the exit-2 cases).
    if caps is None or limit >= 256:
        t.suite.skip("above GL_MAX_SAMPLES", why or f"GL_MAX_SAMPLES {limit}: none to ask above")
    else:
        res, why = t.run(["--samples", str(limit + 1)])
        last = why.splitlines()[-1] if why else ""  # after any driver noise (libEGL warning)
        ok = (res is None and last.startswith("SKIP: multisample: --samples") and
              "GL_MAX_SAMPLES" in last)
        t.suite.check("above GL_MAX_SAMPLES", ok, f"--samples {limit + 1}: {why or 'ran'}")

    # N+1 intensity levels on a slowly leaning edge; 1 sample: 2 (black and white).
    for n in [c for c in [1, 4] if c <= max(limit, 1)]:
        levels_case(t, n)
        prediction(t, f"slow edge samples {n} vs emulation",
                   ["--scene", os.path.join(HERE, "slow_edge.json"), "--samples", str(n)])

    # The shader resolve (--resolve box|tent|gaussian): every sample of the pixel and its
    # neighbours weighted by the filter. Against the emulation with the same positions and
    # weights, as the blit; the wide filters are judged against the filtered reference.
    n = min(4, limit)
    if n < 2:
        t.suite.skip("shader resolve", f"GL_MAX_SAMPLES {limit}: no multisampled target")
        return
    for resolve in ["box", "tent", "gaussian"]:
        for scene in SCENES:
            res = prediction(t, f"{scene} resolve {resolve} vs emulation",
                             ["--builtin", scene, "--samples", str(n), "--resolve", resolve])
            if res is not None and resolve != "box":
                want = f"filtered-{resolve}"
                t.suite.check(f"{scene} resolve {resolve} reference", res["reference"] == want,
                              f"judged against {res['reference']} (want {want})")
    box_equals_blit(t, n)
    accumulated_passes(t, n)
    coverage_controls(t, n)
    smooth_flags(t, n)
    interpenetrating(t, n)
    pixel_aligned_content(t, accum)
    interior_aliasing(t, n)
    sprite_coverage(t, n)


def box_equals_blit(t, n):
    """The box shader resolve averages the pixel's own samples, as glBlitFramebuffer does: the
    same image to one 8-bit step (the blit rounds once into RGBA8, the shader writes floats that
    the PNG rounds; both round the same mean, so a step is the most they may differ)."""
    name = f"resolve box = blit ({n} samples)"
    with tempfile.TemporaryDirectory(prefix="aa-multisample-") as tmp:
        pngs = {}
        for resolve in ["blit", "box"]:
            pngs[resolve] = os.path.join(tmp, resolve + ".png")
            res, why = t.run(["--builtin", "wedges", "--samples", str(n), "--resolve", resolve,
                              "--out", pngs[resolve]])
            if res is None:
                t.suite.skip(name, why)
                return
        a = image_pixels.read_uint8(pngs["blit"])[0].astype(int)
        b = image_pixels.read_uint8(pngs["box"])[0].astype(int)
    worst = int(abs(a - b).max())
    t.suite.check(name, worst <= 1, f"largest difference {worst}/255")


def accumulated_passes(t, n):
    """--passes K: K jittered passes of the N-sample target, accumulated. The prediction is the
    emulation at the K x N effective positions (the offsets are on the 1/256 vertex grid, so it
    is exact up to the samples' RGBA8 storage: the suite's rule again). The positions are K N
    distinct points inside the pixel, their edge-coverage error falls with K, and 4 passes of 4
    samples beat one pass of 4 on every scene's edge RMSE against the exact box."""
    one = {}
    for scene in SCENES:
        one[scene], _ = t.run(["--builtin", scene, "--samples", str(n)])
    rms = {}
    for k in [2, 4]:
        for scene in SCENES:
            res = prediction(t, f"{scene} {k} passes x {n} samples vs emulation",
                             ["--builtin", scene, "--samples", str(n), "--passes", str(k)])
            if res is None:
                continue
            s = res["settings"]
            pos = s["effective_positions"]
            g = granted(res)
            ok = (len(pos) == k * g and len({tuple(p) for p in pos}) == k * g and
                  all(0 <= x < 1 and 0 <= y < 1 for x, y in pos) and res["samples"] == k * g)
            t.suite.check(f"{scene} {k} passes: positions", ok,
                          f"{len(pos)} positions for {k} x {g}, samples {res['samples']}")
            rms[k] = s["pattern_edge_rms"]
            if k == 4 and one[scene] is not None:
                e1, ek = one[scene]["metrics"]["edge"]["rmse"], res["metrics"]["edge"]["rmse"]
                t.suite.check(f"{scene} 4 passes beat 1", ek < e1,
                              f"edge rmse {g} samples {e1:.4f}, 4 x {g} {ek:.4f}")
    if len(rms) == 2:
        t.suite.check("pattern edge error falls with passes", rms[4] < rms[2],
                      f"2 passes {rms[2]:.4f}, 4 passes {rms[4]:.4f}")


def bar_levels(t, args, name):
    """The nine bars of alpha_ramp.json (alpha k/8, 8 px wide): each bar's mean 8-bit level
    over its inner 4 x 12 pixels, or None (skipped)."""
    with tempfile.TemporaryDirectory(prefix="aa-multisample-") as tmp:
        png = os.path.join(tmp, "bars.png")
        res, why = t.run(["--scene", os.path.join(HERE, "alpha_ramp.json"), "--out", png] + args)
        if res is None:
            t.suite.skip(name, why)
            return None, None
        red = image_pixels.read_uint8(png)[0][:, :, 0].astype(float)
    return [float(red[2:14, 8 * k + 2:8 * k + 6].mean()) for k in range(9)], res


def coverage_controls(t, n):
    """glSampleMaski: predicted exactly (a sample whose bit is clear keeps the clear colour).
    glSampleCoverage(V) and alpha-to-coverage leave the choice of samples to the driver, so they
    are checked by their levels: a whole number k of the N samples per pixel, |k - V N| <= 1
    (the spec's "proportional"), monotonic in V, 0 and N at the ends; coverage ignores alpha."""
    for mask in [1, 3, 5, (1 << n) - 1]:
        prediction(t, f"wedges sample mask {mask:#x} vs emulation",
                   ["--builtin", "wedges", "--samples", str(n), "--sample-mask", str(mask)])
    step = 255.0 / n
    for label, runs in [("sample coverage", [(v, ["--sample-coverage", str(v)])
                                             for v in [0, 0.25, 0.4, 0.5, 0.75, 0.9, 1]]),
                        ("alpha to coverage", [(None, ["--alpha-to-coverage"])])]:
        counts = []
        for v, args in runs:
            levels, res = bar_levels(t, ["--samples", str(n)] + args, label)
            if levels is None:
                return
            k = [lv / step for lv in levels]
            whole = all(abs(x - round(x)) < 0.02 for x in k)  # one 8-bit step in 255/N
            if v is None:  # alpha to coverage: bar j has alpha j/8
                want = [j / 8 * n for j in range(9)]
                ok = (whole and all(abs(a - b) <= 1 for a, b in zip(k, want)) and
                      k[0] == 0 and round(k[-1]) == n and k == sorted(k))
                t.suite.check(f"{label} levels", ok,
                              f"samples per bar {[round(x, 2) for x in k]} for alpha j/8 "
                              f"(j = 0..8, {n} samples)")
            else:
                counts.append(round(k[0]))
                ok = whole and max(k) - min(k) < 0.02 and abs(k[0] - v * n) <= 1
                t.suite.check(f"{label} {v}", ok,
                              f"samples per bar {[round(x, 2) for x in k]} (V N = {v * n:g})")
        if counts:
            t.suite.check(f"{label} monotonic", counts == sorted(counts) and counts[0] == 0 and
                          counts[-1] == n, f"samples for V = 0..1: {counts}")


def same_bytes(t, name, base_args, variants):
    """Each variant's --out PNG must have the very bytes of base_args' run."""
    with tempfile.TemporaryDirectory(prefix="aa-multisample-") as tmp:
        def render(tag, args):
            png = os.path.join(tmp, tag + ".png")
            res, why = t.run(base_args + args + ["--out", png])
            return (open(png, "rb").read() if res is not None else None), why
        base, why = render("base", [])
        for tag, args in variants:
            other, why2 = render(tag, args)
            if base is None or other is None:
                t.suite.skip(f"{name} {tag}", why or why2)
                continue
            t.suite.check(f"{name} {tag}", other == base,
                          f"{' '.join(args)}: {'same bytes' if other == base else 'DIFFERENT'}")


def smooth_flags(t, n):
    """GL_LINE/POLYGON/POINT_SMOOTH have no effect while multisampling (spec), and turning them on
    and off again before the draw leaves nothing behind: the very bytes of a run without them,
    on a scene of triangles, lines and points (wedges has all three: the flags act on each)."""
    same_bytes(t, "smooth flags", ["--builtin", "wedges", "--samples", str(n)],
               [("during", ["--smooth-flags", "during"]), ("before", ["--smooth-flags", "before"])])


def interpenetrating(t, n):
    """Two triangles passing through each other, depth-tested: the visible boundary is where their
    depths are equal, and multisampling decides it per sample. Against the emulation (per-sample
    depth on each triangle's plane) and between 1 sample and 16 accumulated passes on the exact
    depth-tested reference."""
    scene = ["--scene", os.path.join(HERE, "interpenetrating.json")]
    for k in [1, n]:
        prediction(t, f"interpenetrating samples {k} vs emulation", scene + ["--samples", str(k)])
    t.between_one_and_sixteen("between 1 and 16 interpenetrating", scene, ["--samples", str(n)])


def pixel_aligned_content(t, accum):
    """The page's claims about 10.2.4 (drawbacks.py): drawn unjittered, the text and the
    frame are crisp (1.00) at every 1/8 px step but lag by up to half a pixel; with 4x MSAA and
    8 accumulated passes they lose no light (intensity within 1% of 1: the box reference's
    area is conserved, rounding aside) and accumulation keeps the position within 0.01 px, but
    the crispness falls below 0.5 at some step (measured 0.28 at half a pixel)."""
    progs = {"multisample": t, "accum_jitter": accum}

    def run(program, args):
        res, why = progs[program].run(args)
        if res is None:
            t.suite.skip(f"pixel-aligned content {program}", why)
        return res
    with tempfile.TemporaryDirectory(prefix="aa-drawbacks-") as tmp:
        results = drawbacks.study(run, tmp)
    for label, d in results.items():
        crisp = drawbacks.spread(d["steps"], "text", 0)
        box = drawbacks.spread(d["steps"], "box", 0)
        light = drawbacks.spread(d["steps"], "text", 1)
        pos = [abs(e) for e in drawbacks.position_errors(d["steps"])]
        if label.startswith("aliased"):
            ok = crisp[0] == 1.0 and box[0] == 1.0 and max(pos) >= 0.375
        else:
            ok = (crisp[0] < 0.5 and crisp[1] == 1.0 and abs(light[0] - 1) < 0.01 and
                  abs(light[1] - 1) < 0.01 and (max(pos) <= 0.01 if "accumulation" in label
                                                else True))
        t.suite.check(f"pixel-aligned content, {label}", ok,
                      f"crispness {crisp[0]:.2f}-{crisp[1]:.2f}, box {box[0]:.2f}-{box[1]:.2f}, "
                      f"intensity {light[0]:.3f}-{light[1]:.3f}, position error up to "
                      f"{max(pos):.3f} px")


def interior_aliasing(t, n):
    """A cosine grating finer than the pixels (--grating P) over the whole window: no geometric
    edge, only shading. Without sample shading a multisampled pixel is shaded once, at its
    centre, so N samples change nothing (interior RMSE equal to one sample's within 1e-4: the
    blit rounds the same values); with --sample-shading each sample is shaded at its position
    and the error must fall below a quarter (measured: 0.2081 -> 0.0308 at 1.3 px, 0.0731 ->
    0.0014 at 2.5 px). Every run against its prediction (the grating sampled where GL shades)."""
    for period in ["1.3", "2.5"]:
        rms = {}
        for k, shading in [(1, []), (n, []), (n, ["--sample-shading"])]:
            tag = f"{k} samples{' sample shading' if shading else ''}"
            res = prediction(t, f"grating {period} px, {tag} vs emulation",
                             ["--grating", period, "--samples", str(k)] + shading)
            if res is None:
                return
            rms[tag] = res["metrics"]["interior"]["rmse"]
        one, plain, shaded = rms.values()
        t.suite.check(f"grating {period} px: samples alone do not help", abs(plain - one) < 1e-4,
                      f"interior rmse 1 sample {one:.4f}, {n} samples {plain:.4f}")
        t.suite.check(f"grating {period} px: sample shading does", shaded < plain / 4,
                      f"interior rmse {n} samples {plain:.4f}, with sample shading {shaded:.4f}")


def sprite_coverage(t, n):
    """The soft-edged sprite (--sprite: alpha from 1 to 0 across a wide band). The shader's own
    gl_SampleMask is predicted exactly (written samples white with the sprite's alpha, the others
    the clear colour). Alpha-to-coverage turns the alpha into k of N samples per pixel: on black
    (alpha_ramp.json's background) the output is k/N and the reference is alpha, so every pixel
    must be a whole k with |k - alpha N| <= 1, and the mean |k - alpha N| at most 1/2 plus an
    8-bit step (a rounding rule; llvmpipe rounds, measured on the bars)."""
    for mask in [1, 5, (1 << n) - 1]:
        prediction(t, f"sprite, shader sample mask {mask:#x} vs emulation",
                   ["--sprite", "--samples", str(n), "--shader-sample-mask", str(mask)])
    name = "sprite alpha to coverage"
    with tempfile.TemporaryDirectory(prefix="aa-multisample-") as tmp:
        out, ref = os.path.join(tmp, "a2c.png"), os.path.join(tmp, "ref.png")
        res, why = t.run(["--sprite", "--alpha-to-coverage", "--samples", str(n), "--scene",
                          os.path.join(HERE, "alpha_ramp.json"), "--out", out, "--ref-out", ref])
        if res is None:
            t.suite.skip(name, why)
            return
        k = image_pixels.read_uint8(out)[0][:, :, 0].astype(float) * n / 255.0
        alpha = image_pixels.read_uint8(ref)[0][:, :, 0].astype(float) / 255.0
    whole = float(abs(k - k.round()).max())
    off = abs(k.round() - alpha * n)
    ok = whole < 0.02 and off.max() <= 1 + n / 255.0 and off.mean() <= 0.5 + n / 255.0
    t.suite.check(name, ok, f"{len(set(k.round().flat))} levels, largest |k - alpha N| "
                            f"{off.max():.3f}, mean {off.mean():.3f} ({n} samples)")
