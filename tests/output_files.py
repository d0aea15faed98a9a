#!/usr/bin/env python3
"""What a run leaves on disk (common/app/sample_app.h, core/atomic_file.h):

  * a failed write (a full disk) exits 1 with ONE stderr line naming the user's path (never a
    temporary) and the reason, and leaves no file, not even a temporary: every output flag of
    multisample alone and all at once, smooth_lines --out, refrast --out and --edge-mask-out,
    imgcompare --diff and --error-mask, aa_scenes --write, PNG and EXR;
  * a --check failure (exit 1) is a judgement: the images asked for ARE written; bad input
    (exit 2) writes none;
  * bytes that are not UTF-8 in a scene's file stem or an output path, with --json: exit 0, the
    JSON line parses (the bytes replaced by U+FFFD), the image is written.

A full disk without mount(2): RLIMIT_FSIZE makes every write past N bytes of a file fail with
EFBIG, as ENOSPC does on a full disk (set in the child; with SIGXFSZ ignored so that write()
returns the error; one case keeps SIGXFSZ's default, which the programs must ignore
themselves). As root where mount works, one case also runs on a real 16 KiB tmpfs.

Usage: output_files.py --bin BUILD/bin. PASS/FAIL lines; exit 1 on any failure, 77 when no
program could be run.
"""
import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile

SKIP = 77
TIMEOUT_S = 300  # a multisample run of the small "edge" scene takes ~1 s; a loaded machine
DRIVER_NOISE = ("libEGL warning", "MESA-LOADER", "MESA: ", "ATTENTION: ", "pci id for fd")
# 64 bytes: smaller than any PNG or EXR the cases write (a PNG header and IHDR alone are 33
# bytes, an EXR header several hundred), larger than 0 so the path checks' empty probe file
# passes as it does on a full disk.
SMALL_LIMIT = 64

failures = 0
ran = 0


def check(name, ok, detail=""):
    global failures
    failures += 0 if ok else 1
    print(f"{'PASS' if ok else 'FAIL'}  {name}" + (f": {detail}" if detail else ""), flush=True)


def limited(limit, ignore_sigxfsz=True):
    def preexec():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        if ignore_sigxfsz:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    return preexec


def run(binary, args, cwd, limit=None, ignore_sigxfsz=True, env_add=None):
    global ran
    env = dict(os.environ, **(env_add or {}))
    p = subprocess.run([os.fsencode(binary)] + [os.fsencode(a) if isinstance(a, str) else a
                                                for a in args],
                       cwd=cwd, capture_output=True, timeout=TIMEOUT_S, env=env,
                       preexec_fn=limited(limit, ignore_sigxfsz) if limit is not None else None)
    ran += 1
    p.err_lines = [l for l in p.stderr.decode("utf-8", "replace").splitlines()
                   if not l.startswith(DRIVER_NOISE)]
    return p


def listing(folder):
    out = set()
    for root, dirs, files in os.walk(folder):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(root, n), folder))
    return out


def fresh(work, name):
    d = os.path.join(work, name)
    os.mkdir(d)
    return d


def expect_write_failure(name, p, cwd, path, reason):
    """exit 1, one stderr line naming `path` and `reason`, no temporary named, nothing left."""
    line = p.err_lines[0] if len(p.err_lines) == 1 else " | ".join(p.err_lines)
    left = sorted(listing(cwd))
    problems = []
    if p.returncode != 1:
        problems.append(f"exit {p.returncode}, expected 1")
    if len(p.err_lines) != 1:
        problems.append(f"{len(p.err_lines)} stderr lines")
    if f"'{path}'" not in line:
        problems.append(f"does not name '{path}'")
    if reason.lower() not in line.lower():
        problems.append(f"does not say '{reason}'")
    if ".tmp." in line:
        problems.append("names a temporary")
    if left:
        problems.append("left " + ", ".join(left))
    check(name, not problems, "; ".join(problems) + f" [stderr: {line[:200]!r}]")


def sizes(folder):
    return {n: os.path.getsize(os.path.join(folder, n)) for n in sorted(os.listdir(folder))}


def full_disk_cases(bindir, work):
    efbig = os.strerror(27)  # EFBIG: "File too large"
    ms = os.path.join(bindir, "multisample")
    scene = ["--builtin", "edge", "--repeat", "1"]
    flags = ["--out", "--ref-out", "--diff-out", "--aliased-out", "--prediction-out"]
    have_gl = False
    if os.access(ms, os.X_OK):
        # Unlimited first: every output is written, and their sizes place the limit below.
        d = fresh(work, "ms_ok")
        p = run(ms, scene + sum([[f, f"o{k}.png"] for k, f in enumerate(flags)], []), d)
        if p.returncode == SKIP:
            print("SKIP  multisample: no GL backend: " + " ".join(p.err_lines)[:160])
        else:
            have_gl = True
            got = sizes(d)
            check("multisample, no limit: all five outputs written", p.returncode == 0 and
                  sorted(got) == [f"o{k}.png" for k in range(5)], f"rc {p.returncode} {got}")
            for k, flag in enumerate(flags):
                for ext in ["png", "exr"]:
                    d = fresh(work, f"ms_{k}_{ext}")
                    p = run(ms, scene + [flag, f"o.{ext}"], d, limit=SMALL_LIMIT)
                    expect_write_failure(f"multisample {flag} o.{ext} on a full disk", p, d,
                                         f"o.{ext}", efbig)
            # All five, the limit one byte under the largest: the others are complete
            # temporaries when it fails, and must go too.
            largest = max(got.values())
            d = fresh(work, "ms_all")
            p = run(ms, scene + sum([[f, f"o{k}.png"] for k, f in enumerate(flags)], []), d,
                    limit=largest - 1)
            big = [n for n, s in got.items() if s == largest][0]
            expect_write_failure(f"multisample, all five outputs, the limit under {big}'s "
                                 f"{largest} bytes", p, d, big, efbig)
            # SIGXFSZ at its default: the program must ignore it itself, or it is killed with
            # its temporaries left.
            d = fresh(work, "ms_sigxfsz")
            p = run(ms, scene + ["--out", "o.png"], d, limit=SMALL_LIMIT, ignore_sigxfsz=False)
            expect_write_failure("multisample --out with SIGXFSZ at its default", p, d, "o.png",
                                 efbig)
    sl = os.path.join(bindir, "smooth_lines")
    if have_gl and os.access(sl, os.X_OK):
        d = fresh(work, "sl")
        p = run(sl, ["--repeat", "1", "--out", "o.png", "--ref-out", "r.exr"], d,
                limit=SMALL_LIMIT)
        if p.returncode != SKIP:
            expect_write_failure("smooth_lines --out --ref-out on a full disk", p, d, "o.png",
                                 efbig)

    rr = os.path.join(bindir, "refrast")
    scene_file = os.path.join(work, "tri.json")
    with open(scene_file, "w") as f:
        json.dump({"width": 32, "height": 32, "projection": {"ortho": [0, 32, 0, 32, -1, 1]},
                   "primitives": [{"type": "triangle", "color": [1, 1, 1, 1],
                                   "vertices": [[1, 1, 0], [30, 5, 0], [9, 29, 0]]}]}, f)
    if os.access(rr, os.X_OK):
        for ext in ["png", "exr"]:
            d = fresh(work, f"rr_{ext}")
            p = run(rr, ["--scene", scene_file, "--out", f"r.{ext}"], d, limit=SMALL_LIMIT)
            expect_write_failure(f"refrast --out r.{ext} on a full disk", p, d, f"r.{ext}", efbig)
        # The image fits, the mask does not... or the other way round: either way neither stays.
        d = fresh(work, "rr_ok")
        p = run(rr, ["--scene", scene_file, "--out", "r.png", "--edge-mask-out", "m.png"], d)
        got = sizes(d)
        check("refrast, no limit: image and mask written", p.returncode == 0 and len(got) == 2,
              f"rc {p.returncode} {got}")
        if len(got) == 2:
            largest = max(got.values())
            big = [n for n, s in got.items() if s == largest][0]
            d = fresh(work, "rr_both")
            p = run(rr, ["--scene", scene_file, "--out", "r.png", "--edge-mask-out", "m.png"], d,
                    limit=largest - 1)
            expect_write_failure(f"refrast --out and --edge-mask-out, the limit under {big}'s",
                                 p, d, big, efbig)

    ic = os.path.join(bindir, "imgcompare")
    inputs = os.path.join(work, "rr_ok")
    if os.access(ic, os.X_OK) and os.path.exists(os.path.join(inputs, "r.png")):
        a = os.path.join(work, "a.exr")
        b = os.path.join(inputs, "r.png")
        run(rr, ["--scene", scene_file, "--out", a, "--mode", "filtered", "--filter", "tent"],
            work)
        for ext in ["png", "exr"]:
            d = fresh(work, f"ic_{ext}")
            p = run(ic, [a, b, "--diff", f"d.{ext}", "--error-mask", f"e.{ext}"], d,
                    limit=SMALL_LIMIT)
            expect_write_failure(f"imgcompare --diff d.{ext} --error-mask on a full disk", p, d,
                                 f"d.{ext}", efbig)

    sc = os.path.join(bindir, "aa_scenes")
    if os.access(sc, os.X_OK):
        d = fresh(work, "scenes")
        p = run(sc, ["--write", "."], d, limit=SMALL_LIMIT)
        line = " ".join(p.err_lines)
        check("aa_scenes --write on a full disk: exit 1, File too large, no file left",
              p.returncode == 1 and efbig in line and not listing(d) and ".tmp." not in line,
              f"rc {p.returncode} left {sorted(listing(d))} [{line[:160]!r}]")

    # A real full disk where this runs as root and may mount (CI: maybe; never required).
    if have_gl and os.geteuid() == 0 and shutil.which("mount"):
        d = fresh(work, "tmpfs")
        m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", d],
                           capture_output=True)
        if m.returncode != 0:
            print("N/A   a real 16 KiB tmpfs: mount refused here (" +
                  m.stderr.decode(errors="replace").strip()[:80] + ")")
        else:
            try:
                p = run(ms, ["--builtin", "perspective", "--repeat", "1"] +
                        sum([[f, f"o{k}.png"] for k, f in enumerate(flags)], []), d)
                line = " ".join(p.err_lines)
                check("multisample, five outputs on a 16 KiB tmpfs: exit 1, no space, no file",
                      p.returncode == 1 and len(p.err_lines) == 1 and
                      os.strerror(28) in line and not listing(d) and ".tmp." not in line,
                      f"rc {p.returncode} left {sorted(listing(d))} [{line[:200]!r}]")
            finally:
                subprocess.run(["umount", d])
    return have_gl


def check_policy_cases(bindir, work):
    """A failing --check writes its images (exit 1); bad input writes none (exit 2)."""
    ms = os.path.join(bindir, "multisample")
    outs = ["--out", "o.png", "--ref-out", "r.exr", "--diff-out", "d.png", "--aliased-out",
            "a.png", "--prediction-out", "p.png"]
    d = fresh(work, "check_fail")
    p = run(ms, ["--builtin", "edge", "--repeat", "1", "--check", "--json"] + outs, d,
            env_add={"AA_FAULT": "check-miss"})
    got = sorted(listing(d))
    try:
        verdict = json.loads(p.stdout)["prediction"]["pass"]
    except (ValueError, KeyError, TypeError):
        verdict = None
    check("a failing --check: exit 1, JSON says pass false, all five images written",
          p.returncode == 1 and verdict is False and got == ["a.png", "d.png", "o.png", "p.png",
                                                             "r.exr"],
          f"rc {p.returncode} pass {verdict} wrote {got} [{' | '.join(p.err_lines)[:160]!r}]")
    d = fresh(work, "check_ok")
    p = run(ms, ["--builtin", "edge", "--repeat", "1", "--check"] + outs, d)
    check("the same --check without the fault: exit 0 (so the fault is what failed it)",
          p.returncode == 0 and len(listing(d)) == 5, f"rc {p.returncode}")
    d = fresh(work, "bad_input")
    p = run(ms, ["--builtin", "edge", "--repeat", "1", "--check", "--samples", "0"] + outs, d,
            env_add={"AA_FAULT": "check-miss"})
    check("bad input with the same outputs: exit 2, no file",
          p.returncode == 2 and not listing(d), f"rc {p.returncode} wrote {sorted(listing(d))}")


def utf8_cases(bindir, work, have_gl):
    """Non-UTF-8 bytes in a scene's stem and an output path, with --json."""
    d = fresh(work, "utf8")
    stem = b"sc\xe8ne"  # Latin-1 e-grave: a valid file name, not UTF-8
    with open(os.path.join(os.fsencode(d), stem + b".json"), "w") as f:
        json.dump({"width": 16, "height": 16, "projection": {"ortho": [0, 16, 0, 16, -1, 1]},
                   "primitives": [{"type": "triangle", "color": [1, 1, 1, 1],
                                   "vertices": [[1, 1, 0], [15, 3, 0], [6, 14, 0]]}]}, f)
    scene = stem + b".json"
    out = b"\xffout.png"

    def parsed(p):
        try:
            return json.loads(p.stdout.decode("utf-8"))
        except (ValueError, UnicodeDecodeError):
            return None

    cases = []
    if have_gl:
        cases.append(("multisample", ["--scene", scene, "--out", out, "--json", "--repeat", "1"],
                      "scene"))
        cases.append(("smooth_lines", ["--scene", scene, "--out", out, "--json", "--repeat",
                                       "1"], "scene"))
    cases.append(("refrast", ["--scene", scene, "--out", out, "--json"], "scene"))
    for prog, args, field in cases:
        binary = os.path.join(bindir, prog)
        if not os.access(binary, os.X_OK):
            continue
        if os.path.exists(os.path.join(os.fsencode(d), out)):
            os.remove(os.path.join(os.fsencode(d), out))
        p = run(binary, args, d)
        j = parsed(p)
        written = os.path.exists(os.path.join(os.fsencode(d), out))
        check(f"{prog} --json, a Latin-1 scene stem and output path: exit 0, JSON, image",
              p.returncode == 0 and j is not None and "\ufffd" in j.get(field, "") and written,
              f"rc {p.returncode} json {'ok' if j else 'unparsed'} written {written} "
              f"[{' | '.join(p.err_lines)[:160]!r}]")
    ic = os.path.join(bindir, "imgcompare")
    if os.access(ic, os.X_OK) and os.path.exists(os.path.join(os.fsencode(d), out)):
        diff = b"d\xe9.png"
        p = run(ic, [out, out, "--json", "--diff", diff], d)
        j = parsed(p)
        check("imgcompare --json, Latin-1 paths: exit 0, JSON, diff written",
              p.returncode == 0 and j is not None and "\ufffd" in j.get("test", "") and
              os.path.exists(os.path.join(os.fsencode(d), diff)),
              f"rc {p.returncode} [{' | '.join(p.err_lines)[:160]!r}]")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--keep", action="store_true")
    opt = ap.parse_args()
    bindir = os.path.abspath(opt.bin)
    work = tempfile.mkdtemp(prefix="aa_output_files.")
    try:
        have_gl = full_disk_cases(bindir, work)
        if have_gl:
            check_policy_cases(bindir, work)
        utf8_cases(bindir, work, have_gl)
    finally:
        if opt.keep:
            print("work folder kept: " + work)
        else:
            shutil.rmtree(work, ignore_errors=True)
    print(f"{failures} failed, {ran} program runs")
    if failures:
        return 1
    return 0 if ran else SKIP


if __name__ == "__main__":
    sys.exit(main())
