"""overdraw's end-to-end checks (tests/test_samples.py calls checks(t) once per backend)."""


def checks(t):
    # K = 3 on "perspective" is left out: its receding checker edges pass exactly through
    # supersample centres (a + 0.5)/3, so ties decide them, and GL's float viewport transform of
    # the 582-pixel-wide big window rounds vertices across 1/768-px snap boundaries the
    # double-precision emulation does not cross: measured 98.2-99.4% agreement (known weakness).
    for scene, factors in [("wedges", [2, 3, 4]), ("perspective", [2, 4])]:
        for factor in factors:
            for filt in ["box", "tent", "gaussian"]:
                t.prediction_case(f"{scene} factor {factor} {filt} vs emulation",
                                  ["--builtin", scene, "--factor", str(factor), "--filter", filt],
                                  factor * factor)
    errs = []
    for factor in [1, 2, 4]:
        res, why = t.run(["--factor", str(factor)])
        if res is None:
            t.suite.skip("convergence", why)
            return
        errs.append(res["metrics"]["edge"]["rmse"])
    t.suite.check("convergence wedges", errs[0] > errs[1] > errs[2],
                  "edge rmse K=1,2,4: " + ", ".join(f"{e:.4f}" for e in errs))
