"""motion_blur's end-to-end checks (tests/test_samples.py calls checks(t) once per backend)."""
import os
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def scene(name):
    return ["--scene", os.path.join(HERE, name + ".json")]


def images(t, runs):
    """Runs each args list with --out to a float EXR; returns the images (numpy, rows top
    first) or None and the reason when a run SKIPs or OpenImageIO is missing."""
    try:
        import OpenImageIO as oiio
    except ImportError:
        return None, "python3-openimageio missing"
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, args in enumerate(runs):
            path = os.path.join(tmp, f"{k}.exr")
            res, why = t.run(args + ["--out", path])
            if res is None:
                return None, why
            out.append(oiio.ImageBuf(path).get_pixels(oiio.FLOAT))
    return out, ""


def checks(t):
    paths = ["fbo", "legacy"]
    # The GL 3.0 path (additive blending into the float sum) on each optimisation.
    for opt in ["none", "accum", "restore"]:
        t.prediction_case(f"fbo-blend {opt} rolling N=16 vs emulation",
                          ["--accum", "fbo-blend", "--static-opt", opt, "--samples", "16"], 16)
    # Prediction: every optimisation, both accumulation paths, the three weightings, spatial
    # patterns, painter's order and the depth test, translation and rotation.
    for accum in paths:
        for opt in ["none", "accum", "restore"]:
            for sc in [[], scene("occlusion")]:
                name = "occlusion" if sc else "rolling"
                t.prediction_case(f"{accum} {opt} {name} N=16 vs emulation",
                                  ["--accum", accum, "--static-opt", opt, "--samples", "16"] + sc,
                                  16)
        for w in ["accelerate", "decelerate", "1,3,0,2"]:
            # Weights up to 2/N (the linear densities): the bound's "samples" is N / 2.
            t.prediction_case(f"{accum} {w} N=8 vs emulation",
                              ["--accum", accum, "--time-weights", w, "--samples", "8"], 4)
        for pattern, n in [("rooks", 8), ("book", 16)]:
            t.prediction_case(f"{accum} {pattern}{n} spin vs emulation",
                              ["--accum", accum, "--pattern", pattern, "--samples", str(n)] +
                              scene("spin"), n)

    # Against the time-integrated exact image: the error falls as N grows, for translation
    # (slide) and rotation (spin). Measured RMSE on osmesa, N = 1, 4, 16: slide 0.122, 0.034,
    # 0.016; spin 0.148, 0.039, 0.013 (the trail of N copies against the continuous blur).
    for name in ["slide", "spin"]:
        errs = []
        for n in [1, 4, 16]:
            res, why = t.run(scene(name) + ["--samples", str(n)])
            if res is None:
                break
            errs.append(res["metrics"]["all"]["rmse"])
        if len(errs) < 3:
            t.suite.skip(f"convergence {name}", why)
            continue
        t.suite.check(f"convergence {name}", errs[0] > errs[1] > errs[2],
                      "rmse N=1,4,16: " + ", ".join(f"{e:.4f}" for e in errs))

    # The optimisations against the full re-render. Tolerance: the float path sums the same
    # RGBA8 passes in another order (float rounding, ~1e-7); the legacy path truncates each
    # pass by under 1/32767 (gl/accumulator.h): 17 passes, 5.2e-4, plus one 8-bit step of
    # GL_RETURN's rounding.
    for accum in paths:
        tol = 1e-5 if accum == "fbo" else 1.0 / 255 + 17 / 32767
        base = ["--accum", accum, "--samples", "16"]
        ims, why = images(t, [base, base + ["--static-opt", "accum"],
                              base + ["--static-opt", "restore"]])
        if ims is None:
            t.suite.skip(f"{accum} accum exact where valid", why)
        else:
            import numpy as np
            for k, opt in [(1, "accum"), (2, "restore")]:
                d = float(np.abs(ims[k] - ims[0]).max())
                t.suite.check(f"{accum} {opt} = full render on 'rolling' (moving parts over "
                              f"black)", d <= tol, f"max |{opt} - none| {d:.2e} (tol {tol:.2e})")
        occ = scene("occlusion")
        ims, why = images(t, [base + occ, base + occ + ["--static-opt", "accum"],
                              base + occ + ["--static-opt", "restore"]])
        if ims is None:
            t.suite.skip(f"{accum} accum breaks under occlusion", why)
            continue
        import numpy as np
        d_restore = float(np.abs(ims[2] - ims[0]).max())
        t.suite.check(f"{accum} restore = full render under occlusion", d_restore <= tol,
                      f"max |restore - none| {d_restore:.2e} (tol {tol:.2e})")
        # Where accum breaks, by how much: the white bar (z 0) covers a pixel for f = 12/48 of
        # the shutter (4 of 16 time samples exactly). Behind the red post (in front, z 0.5) the
        # full render shows the post throughout; accum adds f x white: 0.25 in green and blue.
        # Over the grey plate (behind) the full render blends bar and plate, accum adds the bar
        # to the plate: an excess of f x 0.45 = 0.1125.
        # On the legacy path the post's red, 0.8 + 0.25 = 1.05, wraps around (Mesa's 16-bit
        # accumulation does not saturate) and GL_RETURN clamps the result to 0: 0.8 off.
        diff = np.abs(ims[1] - ims[0])[:, :, :3]
        d = float(diff.max())
        want = 0.8 if accum == "legacy" else 0.25
        post = float(diff[64 - 32, 64, 1])  # row 32 from the bottom, column 64: on the post
        plate = float(diff[64 - 32, 45, 1])  # on the plate, swept by the bar
        black = float(diff[64 - 32, 4, :].max())  # left of everything: only black is swept
        ok = (abs(d - want) <= tol + 1e-6 and abs(post - 0.25) <= tol + 1e-6 and
              abs(plate - 0.1125) <= 1.0 / 255 + tol and black <= tol)
        t.suite.check(f"{accum} accum breaks under occlusion by the stated amount", ok,
                      f"max {d:.4f} ({want} stated), on the post {post:.4f} (0.25), on the plate "
                      f"{plate:.4f} (0.1125), over black {black:.2e} (0); "
                      f"{100 * float((diff.max(axis=2) > 2 / 255).mean()):.1f}% of pixels off "
                      "by more than 2/255")

    # The weights move the blur's centre of light (book: decreasing weights = accelerating).
    # slide.json's quad moves 24 px right; its centre of light lies 24 E[t] further right, with
    # E[t] = sum_k w_k t_k over the 16 samples: 0.5 (box), 0.3359 (accelerate), 0.6641
    # (decelerate). Measured from the images against that, within 0.05 px (the edges' 8-bit
    # rounding and the static blue bar, which weighs the same in all three).
    n = 16
    ts = [(k + 0.5) / n for k in range(n)]
    expect = {"box": 0.5,
              "accelerate": sum(2 * (1 - x) / n * x for x in ts),
              "decelerate": sum(2 * x / n * x for x in ts)}
    ims, why = images(t, [scene("slide") + ["--samples", str(n), "--time-weights", w]
                          for w in expect])
    if ims is None:
        t.suite.skip("weights move the centre of light", why)
        return
    import numpy as np

    def centroid(im):
        # The quad alone: rows above the static bar (y >= 8 from the bottom).
        lum = im[: 48 - 9, :, 0]
        xs = np.arange(lum.shape[1]) + 0.5
        return float((lum * xs).sum() / lum.sum())

    c = {w: centroid(im) for w, im in zip(expect, ims)}
    shift_acc = c["accelerate"] - c["box"]
    shift_dec = c["decelerate"] - c["box"]
    want_acc = 24 * (expect["accelerate"] - 0.5)
    want_dec = 24 * (expect["decelerate"] - 0.5)
    ok = abs(shift_acc - want_acc) <= 0.05 and abs(shift_dec - want_dec) <= 0.05
    t.suite.check("weights move the centre of light", ok,
                  f"accelerate {shift_acc:+.3f} px (want {want_acc:+.3f}), decelerate "
                  f"{shift_dec:+.3f} px (want {want_dec:+.3f}) from box")

    aliasing_checks(t)


def aliasing_checks(t):
    """The spoked wheel (wheel.py) at three speeds that alias at one frame per interval: its
    apparent rotation per frame measured from consecutive frames against the aliasing formula,
    and what motion blur leaves of the false motion."""
    try:
        import numpy as np  # noqa: F401
        import OpenImageIO as oiio
    except ImportError:
        t.suite.skip("wheel aliasing", "python3-openimageio missing")
        return
    import sys
    sys.path.insert(0, HERE)
    import wheel
    frames = 4
    with tempfile.TemporaryDirectory() as tmp:
        for speed in [55, 60, 65]:
            path = os.path.join(tmp, f"wheel{speed}.json")
            wheel.write_scene(path, speed)
            profiles = {}
            for n in [1, 32]:
                profiles[n] = []
                for f in range(frames):
                    out = os.path.join(tmp, f"{speed}_{n}_{f}.exr")
                    res, why = t.run(["--scene", path, "--samples", str(n), "--frame", str(f),
                                      "--out", out])
                    if res is None:
                        t.suite.skip(f"wheel {speed} deg/frame", why)
                        return
                    profiles[n].append(wheel.profile(oiio.ImageBuf(out).get_pixels(oiio.FLOAT)))
            sharp = profiles[1]
            rots = [wheel.phase_rotation(sharp[i], sharp[i + 1]) for i in range(frames - 1)]
            want = wheel.aliased(speed)
            # One sample per pixel moves each spoke edge by whole pixels: at the ring's radii
            # (10 to 25 px) a pixel is 2 to 6 degrees, averaged over both edges of six spokes
            # and 11 radii: measured within 0.19 degrees per pair, 0.1 on the mean; 0.4 / 0.25
            # demanded.
            mean = sum(rots) / len(rots)
            ok = all(abs(r - want) <= 0.4 for r in rots) and abs(mean - want) <= 0.25
            t.suite.check(f"wheel {speed} deg/frame appears to turn {want:+g} deg/frame", ok,
                          "measured " + ", ".join(f"{r:+.2f}" for r in rots) +
                          f" (mean {mean:+.3f})")
            # Blur over the whole frame interval: the spoke pattern's fundamental keeps
            # |sin(N x) / (N sin x)| of its amplitude (wheel.blur_gain: 0.090, 0, 0.076 at 55,
            # 60, 65 deg/frame with 32 samples), so the false motion is that faint; measured
            # within 0.009 of it, 0.02 demanded.
            amp = {n: sum(abs(wheel.fundamental(p)) for p in profiles[n]) / frames
                   for n in profiles}
            gain = amp[32] / amp[1]
            g = wheel.blur_gain(speed, 32)
            t.suite.check(f"wheel {speed} deg/frame: blur leaves {g:.3f} of the spokes' pattern",
                          abs(gain - g) <= 0.02 and gain <= 0.1,
                          f"measured {gain:.4f} of the sharp frames' fundamental")
