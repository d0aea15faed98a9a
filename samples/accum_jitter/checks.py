"""accum_jitter's end-to-end checks (tests/test_samples.py calls checks(t) once per backend)."""


def checks(t):
    paths = ["fbo", "legacy"]
    # Prediction: asymmetric and symmetric sets, ortho and frustum scenes, non-square windows.
    for accum in paths:
        for scene in ["perspective", "wedges"]:
            for pattern, n in [("book", 3), ("rooks", 8), ("halton", 16), ("book", 16)]:
                t.prediction_case(f"{accum} {scene} {pattern}{n} vs emulation",
                                  ["--accum", accum, "--builtin", scene, "--pattern", pattern,
                                   "--samples", str(n)], n)
        t.prediction_case(f"{accum} perspective book8 tent vs emulation",
                          ["--accum", accum, "--pattern", "book", "--samples", "8", "--filter",
                           "tent"], 8)
    # The GL 3.0 path (additive blending into the float sum; bit-equal to fbo on llvmpipe,
    # tests/test_gl_accum.cpp): an asymmetric set, a large one and unequal weights.
    for name, args, n in [("perspective book3", ["--pattern", "book", "--samples", "3"], 3),
                          ("wedges halton16", ["--builtin", "wedges", "--pattern", "halton",
                                               "--samples", "16"], 16),
                          ("perspective book8 tent", ["--pattern", "book", "--samples", "8",
                                                      "--filter", "tent"], 8)]:
        t.prediction_case(f"fbo-blend {name} vs emulation", ["--accum", "fbo-blend"] + args, n)

    # Convergence: edge RMSE against the exact reference falls with N (box filter).
    for scene in ["perspective", "wedges"]:
        errs = []
        for pattern, n in [("grid", 1), ("book", 4), ("book", 16)]:
            res, why = t.run(["--builtin", scene, "--pattern", pattern, "--samples", str(n),
                              "--accum", "fbo"])
            if res is None:
                break
            errs.append(res["metrics"]["edge"]["rmse"])
        if len(errs) < 3:
            t.suite.skip(f"convergence {scene}", why)
            continue
        t.suite.check(f"convergence {scene}", errs[0] > errs[1] > errs[2],
                      "edge rmse N=1,4,16: " + ", ".join(f"{e:.4f}" for e in errs))

    # Stability: 256 passes on both paths.
    results = {}
    for accum in paths:
        res = t.prediction_case(f"{accum} 256 passes vs emulation",
                                ["--accum", accum, "--pattern", "jittered", "--samples", "256"],
                                256)
        if res:
            results[accum] = res
    if "fbo" in results:
        # float32 sums of 256 exact multiples of 1/(255*256): rounding is ~1e-7, so GL's float
        # path may differ from the emulation only where one sample lies within float error of
        # an edge (one sample = 1/256 here): at most one 8-bit step, nowhere drift. (1.5 steps:
        # a float k/255 lies a hair above the double k/255.)
        m = results["fbo"]["prediction"]["max_abs"]
        t.suite.check("fbo 256 passes: no drift", m <= 1.5 / 255, f"max vs emulation {m:.6f}")
    if "legacy" in results:
        # Mesa's glAccum truncates c*w*32767 each pass: at most 1/32767 lost per pass, so 256
        # passes may lose 256/32767 = 0.0078 (2/255) before GL_RETURN rounds to 8 bits: bound
        # 3/255. A wrap above 1.0 would show as an error near 1.
        m = results["legacy"]["prediction"]["max_abs"]
        t.suite.check("legacy 256 passes: bounded truncation, no wrap", m <= 3.0 / 255,
                      f"max vs emulation {m:.6f} (bound {3 / 255:.6f})")
