#!/usr/bin/env python3
"""End-to-end checks of each sample's output, read from its one-line --json result.

Each sample's checks live in its folder (samples/<name>/checks.py, named by its sample.json);
this file holds what they share. Three kinds of check, each able to fail:
  prediction  GL's image against the reference's emulation of the same technique (the same
              sample positions, weights, fill rule and 8-bit passes): what a correct GL must
              output. Fails on a jitter sign error, swapped axes, wrong weights, a driver that
              ignores multisampling... Asymmetric patterns are used on purpose: the book's 4-, 5-
              and 16-sample sets are point-symmetric, so a sign error is invisible with them.
  convergence the error against the exact box reference falls as the sample count grows.
  stability   hundreds of passes neither drift nor wrap; legacy and float paths differ only by
              the legacy path's per-pass truncation, bounded analytically.
Prints one line per case and a closing "N passed, M failed[, K skipped]" line.
"""
import argparse
import importlib.util
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import aa_worker  # noqa: E402  (one --batch worker per program, core/worker.h)
import sample_folders  # noqa: E402  (scripts/: the sample folders and their declarations)

SKIP = 77


class RunFailed(Exception):
    """A run that exited non-zero: its command, status, the numbers of its --json line (a
    --check that missed prints them before exiting 1) and its last stderr line."""


def numbers(result):
    """The figures a reader of a failure needs, from a --json result."""
    p, e = result.get("prediction") or {}, result.get("metrics", {}).get("edge", {})
    parts = []
    if p:
        parts.append(f"prediction {100 * p.get('fraction_within', 0):.2f}% within "
                     f"{p.get('tolerance', 0):.4f}, max {p.get('max_abs', 0):.4f}")
    if "rmse" in e:
        parts.append(f"edge rmse {e['rmse']:.4f}")
    return "; ".join(parts)


def run(binary, args):
    p = aa_worker.run([binary] + args + ["--json", "--repeat", "1"], timeout=300)
    if p.returncode == SKIP:
        return None, p.stderr.strip()
    lines = p.stdout.strip().splitlines()
    if p.returncode != 0:
        said = p.stderr.strip().splitlines()[-1:] or [""]
        try:
            figures = numbers(json.loads(lines[-1])) if lines else ""
        except ValueError:
            figures = ""
        raise RunFailed(f"{os.path.basename(binary)} {' '.join(args)}: exit {p.returncode}"
                        + (f" ({figures})" if figures else "") + f": {said[0]}")
    return json.loads(lines[-1]), ""


class Suite:
    def __init__(self):
        self.passed = self.failed = self.skipped = 0

    def check(self, name, ok, detail):
        print(f"{'PASS' if ok else 'FAIL'}  {name}: {detail}")
        if ok:
            self.passed += 1
        else:
            self.failed += 1

    def skip(self, name, why):
        print(f"SKIP  {name}: {why}")
        self.skipped += 1


def prediction_case(suite, binary, name, args, samples):
    res, why = run(binary, args)
    if res is None:
        suite.skip(name, why)
        return None
    p = res["prediction"]
    # <= 2/255 on >= 99% of pixels (the 2/255: one 8-bit step of the pass plus one of
    # the read-back), and no pixel off by more than two samples' worth of full contrast (colours
    # lie in [0,1], so two samples weigh at most 2/N) plus those two steps.
    bound = 2.0 / samples + 2.0 / 255
    ok = p["fraction_within"] >= 0.99 and p["max_abs"] <= bound
    suite.check(name, ok, f"{100 * p['fraction_within']:.2f}% within {p['tolerance']:.4f}, "
                          f"max {p['max_abs']:.4f} (bound {bound:.4f})")
    return res


class Target:
    """What a sample's checks(t) (samples/<name>/checks.py) works with: one program on one
    backend, the suite that counts the results, and the two ways to run it."""

    def __init__(self, suite, binary, backend):
        self.suite, self.binary, self.backend = suite, binary, backend

    def run(self, args):
        return run(self.binary, ["--backend", self.backend] + args)

    def prediction_case(self, name, args, samples):
        return prediction_case(self.suite, self.binary, name, ["--backend", self.backend] + args,
                               samples)

    def sibling(self, program):
        """Another program of the same bin folder, on the same backend and suite."""
        return Target(self.suite, os.path.join(os.path.dirname(self.binary), program),
                      self.backend)

    def between_one_and_sixteen(self, name, scene_args, args):
        """This program's run on `scene_args + args`: its edge RMSE against the exact box
        reference must lie strictly between one aliased sample's (multisample --samples 1) and
        that of 16 accumulated passes of the book's pattern (accum_jitter, float FBO), the
        yardstick the multisample and polygon_smooth checks share. Returns this program's
        result (None when skipped)."""
        res, why = self.run(scene_args + args)
        one, why1 = self.sibling("multisample").run(scene_args + ["--samples", "1"])
        acc, why16 = self.sibling("accum_jitter").run(
            scene_args + ["--pattern", "book", "--samples", "16", "--accum", "fbo"])
        if res is None or one is None or acc is None:
            self.suite.skip(name, why or why1 or why16)
            return None
        e1, e, e16 = (r["metrics"]["edge"]["rmse"] for r in (one, res, acc))
        self.suite.check(name, e1 > e > e16, f"edge rmse 1 sample {e1:.4f}, "
                                             f"{' '.join(args)} {e:.4f}, 16 passes {e16:.4f}")
        return res


def load_checks(sample):
    decl = sample_folders.discover()[sample]
    path = decl["dir"] / decl["checks"]
    spec = importlib.util.spec_from_file_location(f"checks_{sample}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.checks


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--sample", required=True,
                    choices=[n for n, d in sample_folders.discover().items() if "checks" in d])
    ap.add_argument("--backend", required=True)
    a = ap.parse_args()
    binary = os.path.join(a.bin, a.sample)
    suite = Suite()
    # Probe the backend once so an unavailable one is one SKIP, not dozens.
    probe = subprocess.run([binary, "--backend", a.backend, "--caps", "--json"],
                           capture_output=True, text=True)
    if probe.returncode == SKIP:
        print(f"SKIP: {probe.stderr.strip()}")
        return SKIP
    try:
        load_checks(a.sample)(Target(suite, binary, a.backend))
    except RunFailed as e:  # the sample's remaining cases need this run: they are not run
        suite.check(a.sample, False, str(e))
    print(f"{suite.passed} passed, {suite.failed} failed, {suite.skipped} skipped")
    if suite.failed:
        return 1
    return SKIP if suite.passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
