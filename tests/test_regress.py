#!/usr/bin/env python3
"""aa_regress on a scene folder made here (three small scenes; technique overdraw, the cheapest).

Parts (each prints PASS/FAIL lines; exit 1 on any failure, 77 when no GL backend renders):
  correct   a correct folder passes on every backend that renders; lines come in the same
            stable order with -j 2 as with -j 1; JUnit XML and results.json are well formed.
  faults    each injected fault (aa_regress --inject-fault: half-pixel-shift, wrong-blend,
            missing-aa, flipped-rows, double-gamma: a post-processing step on the rendered image,
            tools/aa_regress/faults.h) fails every test, the message naming a metric and its
            bound; the failed folder and the HTML page hold the images; --rerun-failed reruns
            only the failures.
  update    --update missing|failed|force change exactly the baselines they say, --dry-run
            and a run without --update change nothing (SHA-256 of every file); provenance is in
            each PNG.
  lists     skip and known-failure lists: a skip names its reason, a known failure that fails
            is XFAIL, one that passes is XPASS and fails the run; a sidecar's warning tier gives
            WARN, its tolerance a failure naming the sidecar.
  sigkill   `--update force` killed (SIGKILL) at 20 random moments (half anywhere in the run,
            half in the write phase, just after a file was reported written): every baseline is
            the old file or the new one, never partial, the next run says which were updated,
            and the next update removes the killed runs' temporaries.
  bad       missing folder, sidecar with an unknown field, unknown technique: exit 2, one
            stderr line naming the problem, no baseline touched.
  corrupt   a truncated, 0-byte or unreadable baseline and one of another size: that test's
            FAIL naming the file and the reason, the other tests still run and results.json,
            junit.xml and index.html are written; --update failed and --update force rewrite it.
  scenes    one malformed scene, a sidecar the technique refuses (the sample exits 2), a sidecar
            without its scene and a scene whose file name is not UTF-8: that scene's ERROR row
            (results.json, junit.xml <error>, index.html) naming file and reason, one stderr line
            each, the good scenes still run and pass, exit 2.
  inputs    aa_regress's own inputs: a bounds file without techniques or of the wrong shape, a
            malformed results.json for --rerun-failed, --out equal to, inside or containing the
            scenes folder, an unwritable --out or baseline folder (refused before rendering):
            exit 2, one line naming file and problem, nothing written; a filter that matches
            nothing: exit 77 with a SKIP: line.
"""
import argparse
import hashlib
import json
import os
import random
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import aa_worker  # noqa: E402  (a worker per program, so the image module loads once)

SKIP = 77
FAULTS = ["half-pixel-shift", "wrong-blend", "missing-aa", "flipped-rows", "double-gamma"]
failed = 0
ALL_BACKENDS = []  # the backends that render here (part_correct runs on each)


def check(name, ok, detail=""):
    global failed
    print(f"{'PASS' if ok else 'FAIL'}  {name}" + (f": {detail}" if detail and not ok else ""))
    failed += not ok


def scene(name, tris, w=40, h=32):
    """A small scene: opaque triangles of mid-range colours (a gamma or blend error moves them)
    on a grey background, asymmetric (a row flip moves it)."""
    return {"name": name, "width": w, "height": h, "background": [0.2, 0.2, 0.25, 1.0],
            "projection": {"ortho": [0.0, float(w), 0.0, float(h), -1.0, 1.0]},
            "primitives": [{"type": "triangle", "color": c, "vertices": v} for c, v in tris]}


SCENES = {
    "a_tri": scene("a_tri", [([0.8, 0.3, 0.2, 1.0], [[2.3, 1.7, 0], [37.1, 9.4, 0], [9.6, 30.2, 0]])]),
    "b_two": scene("b_two", [([0.3, 0.6, 0.9, 1.0], [[1.5, 2.5, 0], [20.2, 3.1, 0], [6.4, 28.7, 0]]),
                             ([0.9, 0.8, 0.3, 1.0], [[18.3, 6.2, 0], [38.6, 12.9, 0], [24.1, 29.4, 0]])]),
    "c_thin": scene("c_thin", [([0.7, 0.7, 0.5, 1.0], [[3.2, 4.1, 0], [36.7, 8.3, 0], [3.9, 7.6, 0]]),
                               ([0.5, 0.9, 0.6, 1.0], [[10.5, 12.5, 0], [30.5, 12.5, 0], [20.5, 28.5, 0]])]),
}


def make_folder(root):
    d = Path(root) / "scenes"
    d.mkdir(parents=True)
    for n, s in SCENES.items():
        (d / f"{n}.json").write_text(json.dumps(s))
    return d


def hashes(folder):
    out = {}
    for p in sorted(Path(folder).rglob("*")):
        if p.is_file():
            out[str(p.relative_to(folder))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def provenance(png):
    data = Path(png).read_bytes()
    i = 8
    while i < len(data):
        n = struct.unpack(">I", data[i:i + 4])[0]
        if data[i + 4:i + 8] == b"tEXt":
            key, _, text = data[i + 8:i + 8 + n].partition(b"\0")
            if key == b"aa-regress":
                return json.loads(text)
        i += 12 + n
    return None


class Regress:
    def __init__(self, exe, folder, out, backends):
        self.exe, self.folder, self.out, self.backends = exe, folder, out, backends

    def cmd(self, *args, backends=None):
        return [self.exe, str(self.folder), "--technique", "overdraw", "--out", str(self.out),
                "--backend", backends or self.backends, *args]

    def run(self, *args, backends=None):
        # Through a worker of aa_regress (scripts/aa_worker.py): its image module is loaded once,
        # not once per run (0.44 s each, half of the suite's start-up time otherwise).
        return aa_worker.run(self.cmd(*args, backends=backends), timeout=300)


def test_lines(stdout):
    return [ln for ln in stdout.splitlines()
            if ln[:5] in ("PASS ", "FAIL ", "WARN ", "SKIP ", "XFAIL", "XPASS", "ERROR")]


def part_correct(r):
    both = r.backends
    r.backends = ",".join(ALL_BACKENDS)
    p = r.run("-j", "1")
    p2 = r.run("-j", "2")
    check("correct folder passes on " + r.backends, p.returncode == 0, p.stdout + p.stderr)
    lines = test_lines(p.stdout)
    check("one line per scene x backend", len(lines) == len(SCENES) * len(r.backends.split(",")),
          p.stdout)
    check("-j 2 prints the same lines in the same order", test_lines(p2.stdout) == lines,
          p2.stdout)
    junit = ET.parse(r.out / "junit.xml").getroot()
    cases = junit.findall(".//testcase")
    check("junit.xml: one testcase per test, none failing",
          len(cases) == len(lines) and not junit.findall(".//failure"), ET.tostring(junit)[:300])
    res = json.loads((r.out / "results.json").read_text())
    check("results.json: every test passes with both exact metrics and their bounds",
          all(t["status"] == "pass" and {"interior_max_abs", "edge_rmse"} <= set(t["metrics"])
              and {"interior_max_abs", "edge_rmse"} <= set(t["bounds"]) for t in res["tests"]),
          json.dumps(res["tests"][0])[:300])
    r.backends = both  # the other parts on one backend: they test aa_regress, not the driver


def part_faults(r):
    for fault in FAULTS:
        p = r.run("--inject-fault", fault, "-j", "2")
        lines = [ln for ln in p.stdout.splitlines()]
        fails = [ln for ln in test_lines(p.stdout) if ln.startswith("FAIL ")]
        msgs = [ln.strip() for ln in lines if ln.startswith("      exact reference:")]
        named = all(any(m in x for m in ("interior_max_abs", "edge_rmse")) and " > " in x and
                    "bound from" in x for x in msgs)
        check(f"fault {fault}: every test fails, naming metric and bound",
              p.returncode == 1 and len(fails) == len(test_lines(p.stdout)) and msgs and named,
              p.stdout[-600:] + p.stderr)
    # The last run's artefacts (double-gamma) and the page.
    res = json.loads((r.out / "results.json").read_text())
    t = res["tests"][0]
    folder = r.out / "failed" / t["id"].replace("/", "~")
    check("failed/ holds test, reference and the amplified diff",
          all((folder / f).is_file() for f in ("test.png", "reference.png", "diff_reference.png")),
          str(sorted(os.listdir(r.out / "failed"))))
    page = (r.out / "index.html").read_text()
    check("index.html shows side by side, flicker and diff views",
          "test.png" in page and "flicker" in page and "diff_reference.png" in page)
    p = r.run("--rerun-failed", "--filter", "a_tri/*")
    check("--rerun-failed reruns only the failures (and these now pass)",
          p.returncode == 0 and len(test_lines(p.stdout)) == len(r.backends.split(",")) and
          all("a_tri/" in ln for ln in test_lines(p.stdout)), p.stdout + p.stderr)


def part_update(r, baselines):
    before = hashes(baselines) if baselines.exists() else {}
    p = r.run("--update", "missing", "--dry-run")
    check("--update missing --dry-run writes nothing",
          p.returncode == 0 and (hashes(baselines) if baselines.exists() else {}) == before and
          p.stdout.count("DRY ") == len(test_lines(p.stdout)), p.stdout)
    p = r.run("--update", "missing")
    h1 = hashes(baselines)
    check("--update missing writes one baseline per test", p.returncode == 0 and
          len(h1) == len(test_lines(p.stdout)), p.stdout + p.stderr)
    png = next(Path(baselines).rglob("*_1.png"))
    prov = provenance(png) or {}
    check("provenance in the PNG: renderer, Mesa version, backend, CPU vendor, suite version",
          all(prov.get(k) for k in ("renderer", "mesa_version", "backend", "cpu_vendor",
                                    "suite_version")), str(prov))
    p = r.run()
    check("a run with baselines passes, naming the one that matched",
          p.returncode == 0 and all("(baseline " in ln and "_1.png)" in ln for ln in test_lines(p.stdout)),
          p.stdout)
    for args in (["--update", "missing"], ["--update", "failed"], ["--update", "force", "--dry-run"],
                 []):
        r.run(*args)
        check(f"{' '.join(args) or 'no --update'} changes nothing here", hashes(baselines) == h1)
    # One test's baseline replaced by a wrong image (forced): only that file changes.
    r.run("--update", "force", "--inject-fault", "double-gamma", "--filter", "b_two/*")
    h2 = hashes(baselines)
    changed = sorted(k for k in h1 if h1[k] != h2.get(k))
    check("--update force --filter b_two changes exactly b_two's baselines",
          changed and all("b_two" in k for k in changed) and
          len(changed) == len(r.backends.split(",")), str(changed))
    p = r.run()
    check("then b_two fails against its baseline, saying what rendered each side",
          p.returncode == 1 and "baseline: baseline_max_abs" in p.stdout and
          "rendered by" in p.stdout and "this run:" in p.stdout, p.stdout[-800:])
    r.run("--update", "failed", "--dry-run")
    check("--update failed --dry-run changes nothing", hashes(baselines) == h2)
    p = r.run("--update", "failed")
    check("--update failed rewrites exactly the failed ones (back to the first bytes)",
          hashes(baselines) == h1, p.stdout)
    # A second accepted baseline: _2 matches, and the result names it.
    for f in changed:
        src = baselines / f
        shutil.copyfile(src, str(src).replace("_1.png", "_2.png"))
    r.run("--update", "force", "--inject-fault", "double-gamma", "--filter", "b_two/*")
    p = r.run("--filter", "b_two/*")
    check("several accepted baselines: _2 matches and is named",
          p.returncode == 0 and all("_2.png)" in ln for ln in test_lines(p.stdout)), p.stdout)
    for f in changed:
        os.unlink(str(baselines / f).replace("_1.png", "_2.png"))
    r.run("--update", "force", "--filter", "b_two/*")
    check("--update force restores them", hashes(baselines) == h1)


def part_lists(r):
    lists = r.folder / "regress.lists.json"
    lists.write_text(json.dumps({"skip": [{"test": "a_tri/*", "reason": "testing skips"}],
                                 "known_failures": [{"test": "b_two/*", "reason": "testing xpass"}]}))
    p = r.run()
    check("a skip-list entry SKIPs with its reason", "SKIP  a_tri/overdraw" in p.stdout and
          "testing skips" in p.stdout, p.stdout)
    check("a known failure that passes is XPASS and fails the run",
          p.returncode == 1 and "XPASS b_two/overdraw" in p.stdout, p.stdout)
    p = r.run("--inject-fault", "flipped-rows", "--filter", "b_two/*")
    check("a known failure that fails is XFAIL (exit 0)", p.returncode == 0 and
          "XFAIL b_two/overdraw" in p.stdout, p.stdout)
    lists.unlink()
    # The sidecar's tolerance and warning tier, named in the messages.
    side = r.folder / "a_tri.regress.json"
    side.write_text(json.dumps({"techniques": {"overdraw": {"warn": {"edge_rmse": 1e-4}}}}))
    p = r.run("--filter", "a_tri/*")
    check("a sidecar's warning tier gives WARN naming metric, tier and bound (exit 0)",
          p.returncode == 0 and "WARN  a_tri/overdraw" in p.stdout and
          "edge_rmse" in p.stdout and "warning tier 0.0001" in p.stdout, p.stdout)
    side.write_text(json.dumps({"tolerance": {"edge_rmse": 1e-4}}))
    p = r.run("--filter", "a_tri/*")
    check("a sidecar's tolerance fails naming metric, bound and the sidecar",
          p.returncode == 1 and "edge_rmse" in p.stdout and "> 0.0001 (bound from a_tri.regress.json)"
          in p.stdout, p.stdout)
    side.unlink()


def part_sigkill(r, baselines, tries):
    backend = r.backends.split(",")[0]
    r.run("--update", "force", "--inject-fault", "double-gamma", backends=backend)
    old = {k: (baselines / k).read_bytes() for k in hashes(baselines) if f".{backend}_" in k}
    t0 = time.monotonic()
    r.run("--update", "force", backends=backend)
    duration = time.monotonic() - t0
    new = {k: (baselines / k).read_bytes() for k in old}
    check("old and new baselines differ", all(old[k] != new[k] for k in old))
    rng = random.Random(15)
    partial = []
    mixes = 0
    states = {}  # number of baselines updated when killed -> tries
    for i in range(tries):
        for k, v in old.items():
            (baselines / k).write_bytes(v)
        proc = subprocess.Popen(r.cmd("--update", "force", backends=backend),
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        if i % 2:  # at a random moment of the whole run (mostly while rendering)
            time.sleep(rng.uniform(0, duration))
        else:  # in the write phase: after the k-th file is complete, 0-3 ms later
            k = rng.randrange(1, len(old) + 1)
            seen = 0
            while seen < k:
                line = proc.stdout.readline()
                if not line:
                    break
                seen += line.startswith(b"WROTE ")
            time.sleep(rng.uniform(0, 0.003))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc.stdout.close()
        now = {k: (baselines / k).read_bytes() for k in old}
        partial += [k for k in old if now[k] not in (old[k], new[k])]
        updated = {k for k in old if now[k] == new[k]}
        mixes += 0 < len(updated) < len(old)
        states[len(updated)] = states.get(len(updated), 0) + 1
    check(f"{tries} SIGKILLs during --update force: every baseline old or new", not partial,
          str(partial))
    # The last state: the next run names the updated ones (they match) and the others (they fail).
    p = r.run(backends=backend)
    said_new = {ln.split()[1] for ln in test_lines(p.stdout) if ln.startswith("PASS ")}
    said_old = {ln.split()[1] for ln in test_lines(p.stdout) if ln.startswith("FAIL ")}
    truth_new = {k.split("/")[1] + "/overdraw/" + backend for k in old if (baselines / k).read_bytes() == new[k]}
    check("the next run says which were updated", said_new == truth_new and
          len(said_new) + len(said_old) == len(old), f"{said_new} vs {truth_new}")
    print(f"      ({mixes} of {tries} kills left some baselines updated and others not; "
          f"updated files -> tries: {dict(sorted(states.items()))})")
    r.run("--update", "force", backends=backend)
    stale = [p.name for p in baselines.rglob(".*")]
    check("the next update removes the killed runs' temporaries", not stale, str(stale))


def part_bad(r, baselines):
    exe = r.exe
    h = hashes(baselines)

    def bad(name, cmd, words, setup=None, undo=None):
        if setup:
            setup()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        finally:
            if undo:
                undo()
        err = [ln for ln in p.stderr.splitlines() if ln.strip()]
        ok = (p.returncode == 2 and len(err) == 1 and
              all(w.lower() in err[0].lower() for w in words))
        check(f"bad input: {name}: exit 2, one line naming it", ok,
              f"rc {p.returncode}: {p.stderr.strip()[:300]}")
        check(f"bad input: {name}: no baseline touched", hashes(baselines) == h)

    bad("missing folder", [exe, str(r.folder / "nope")], ["nope", "does not exist"])
    side = r.folder / "a_tri.regress.json"
    bad("sidecar with an unknown field", r.cmd(), ["a_tri.regress.json", "unknown field", "colour"],
        lambda: side.write_text(json.dumps({"techniques": {"overdraw": {}}, "colour": 1})),
        lambda: side.unlink())
    bad("unknown technique", [exe, str(r.folder), "--technique", "nosuch"], ["nosuch"])
    bad("--dry-run without --update", r.cmd("--dry-run"), ["--dry-run"])


def run_bytes(cmd):
    """Run without the worker: stdout/stderr as bytes decoded leniently (a non-UTF-8 byte in
    them must not stop the test from judging the run)."""
    p = subprocess.run(cmd, capture_output=True, timeout=300)
    return p.returncode, p.stdout.decode("utf-8", "replace"), p.stderr.decode("utf-8", "replace")


def stderr_lines(err):
    return [ln for ln in err.splitlines() if ln.strip()]


def fresh_out(r):
    """Removes --out so that a run's reports are seen to be written by that run."""
    shutil.rmtree(r.out, ignore_errors=True)


def reports(r):
    """results.json, junit.xml and index.html of the last run, parsed; None for one missing or
    not well formed."""
    try:
        res = json.loads((r.out / "results.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        res = None
    try:
        junit = ET.parse(r.out / "junit.xml").getroot()
    except (OSError, ET.ParseError):
        junit = None
    try:
        page = (r.out / "index.html").read_text(encoding="utf-8")
    except (OSError, ValueError):
        page = None
    return res, junit, page


def part_corrupt(r, baselines):
    """A baseline that cannot be used is its test's failure; the update modes replace it."""
    if not list(baselines.rglob("*_1.png")):
        r.run("--update", "missing")
    h = hashes(baselines)
    png = sorted(baselines.rglob("*_1.png"))[0]
    good = png.read_bytes()
    backend = png.name.split(".")[1].split("_")[0]  # <technique>.<backend>_1.png
    test_id = f"{png.parent.name}/overdraw/{backend}"
    n_tests = len(SCENES) * len(r.backends.split(","))

    def judged(name, words):
        fresh_out(r)
        p = r.run()
        lines = test_lines(p.stdout)
        mine = [ln for ln in lines if ln.split()[1] == test_id]
        others = [ln for ln in lines if ln.split()[1] != test_id]
        check(f"{name} baseline: exit 1, its test FAILs naming the file and the reason",
              p.returncode == 1 and len(mine) == 1 and mine[0].startswith("FAIL ") and
              all(w.lower() in p.stdout.lower() for w in [png.name, *words]),
              f"rc {p.returncode}: {p.stdout[-700:]} {p.stderr[-300:]}")
        check(f"{name} baseline: the other tests still run and pass",
              len(lines) == n_tests and all(ln.startswith("PASS ") for ln in others), p.stdout)
        res, junit, page = reports(r)
        row = [t for t in (res or {}).get("tests", []) if t.get("id") == test_id]
        check(f"{name} baseline: results.json, junit.xml and index.html written, the test failed",
              row and row[0]["status"] == "fail" and junit is not None and page is not None and
              len(junit.findall(".//failure")) == 1, str(row)[:300])

    # A truncated file: --update missing leaves it (the test has a baseline), failed rewrites it.
    png.write_bytes(good[:len(good) // 2])
    judged("truncated", ["truncated"])
    r.run("--update", "missing")
    check("truncated baseline: --update missing leaves it", png.read_bytes() == good[:len(good) // 2])
    # (The run that updates still exits 1: its test failed against what was stored.)
    p = r.run("--update", "failed")
    check("truncated baseline: --update failed rewrites it (the first bytes again)",
          hashes(baselines) == h, p.stdout[-500:] + p.stderr)
    # A 0-byte file, then one that is not a PNG at all: --update force rewrites them.
    for name, data, words in (("0-byte", b"", ["empty"]), ("non-PNG", b"GIF89a...", ["PNG"])):
        png.write_bytes(data)
        judged(name, words)
        p = r.run("--update", "force")
        check(f"{name} baseline: --update force rewrites it", hashes(baselines) == h,
              p.stdout[-500:] + p.stderr)
    if os.geteuid() != 0:
        png.chmod(0)
        judged("unreadable", ["cannot be read"])
        r.run("--update", "failed")
        check("unreadable baseline: --update failed rewrites it", hashes(baselines) == h)
        png.chmod(0o644)
    else:
        print("N/A   unreadable baseline (running as root: read bits are ignored)")
    # A baseline of another size (the scene's size changed): --update force replaces it.
    d = Path(tempfile.mkdtemp(dir=r.out.parent))
    (d / "small.json").write_text(json.dumps(dict(SCENES[png.parent.name], width=20, height=16)))
    subprocess.run([str(Path(r.exe).parent / "overdraw"), "--scene", str(d / "small.json"),
                    "--out", str(d / "x.png"), "--backend", backend], capture_output=True)
    png.write_bytes((d / "x.png").read_bytes())
    judged("another size", ["20x16", "40x32"])
    p = r.run("--update", "force")
    check("baseline of another size: --update force replaces it", hashes(baselines) == h,
          p.stdout[-500:] + p.stderr)
    png.write_bytes(good)
    p = r.run()
    check("after the updates every test passes again", p.returncode == 0, p.stdout[-500:])


def part_scenes(r):
    """A malformed scene is its own ERROR row; the good scenes still run; exit 2."""
    nb = len(r.backends.split(","))
    backend = r.backends.split(",")[0]
    folder = r.folder

    def one_bad(name, setup, undo, bad_id, words, good_tests):
        setup()
        fresh_out(r)
        try:
            rc, out, err = run_bytes(r.cmd())
        finally:
            undo()
        lines = test_lines(out)
        errors = [ln for ln in lines if ln.startswith("ERROR")]
        passes = [ln for ln in lines if ln.startswith("PASS ")]
        check(f"{name}: exit 2, an ERROR line for {bad_id} naming file and reason",
              rc == 2 and len(errors) == 1 and errors[0].split()[1].rstrip(":") == bad_id and
              all(w.lower() in out.lower() for w in words), f"rc {rc}: {out[-600:]} {err[-300:]}")
        check(f"{name}: every good test still runs and passes", len(passes) == good_tests and
              len(lines) == good_tests + 1, out[-600:])
        errs = stderr_lines(err)
        check(f"{name}: one stderr line naming it", len(errs) == 1 and
              all(w.lower() in errs[0].lower() for w in words), err[-400:])
        res, junit, page = reports(r)
        rows = [t for t in (res or {}).get("tests", []) if t.get("status") == "error"]
        check(f"{name}: results.json, junit.xml and index.html written, the error row in each",
              len(rows) == 1 and rows[0]["id"] == bad_id and junit is not None and
              len(junit.findall(".//error")) == 1 and junit.find(".//testsuite").get("errors") == "1"
              and page is not None and bad_id in page and
              len((res or {}).get("tests", [])) == good_tests + 1, str(rows)[:300])

    bad_scene = folder / "d_bad.json"
    one_bad("malformed scene", lambda: bad_scene.write_text('{"width": 40, '),
            bad_scene.unlink, "d_bad", ["d_bad.json", "JSON"], len(SCENES) * nb)
    side = folder / "a_tri.regress.json"
    refused_args = {"techniques": {"overdraw": {"args": ["--factor", "0"], "backends": [backend]}}}
    one_bad("sidecar args the technique refuses (it exits 2)",
            lambda: side.write_text(json.dumps(refused_args)), side.unlink,
            f"a_tri/overdraw/{backend}", ["a_tri.regress.json", "--factor", "bad input"],
            (len(SCENES) - 1) * nb)
    orphan = folder / "zz_orphan.regress.json"
    one_bad("sidecar without its scene", lambda: orphan.write_text("{}"), orphan.unlink,
            "zz_orphan", ["zz_orphan.regress.json", "no scene"], len(SCENES) * nb)
    raw = os.path.join(os.fsencode(str(folder)), b"\xff_latin1.json")

    def put_raw():
        with open(raw, "w") as f:
            json.dump(SCENES["a_tri"], f)

    one_bad("scene file name not UTF-8", put_raw, lambda: os.unlink(raw), "\\xff_latin1",
            ["\\xff_latin1", "UTF-8"], len(SCENES) * nb)


def part_inputs(r, tmp):
    """aa_regress's own inputs: exit 2 with one line naming file and problem, nothing written."""
    folder = r.folder
    base = [r.exe, str(folder), "--technique", "overdraw", "--backend", r.backends.split(",")[0]]

    def refused(name, cmd, words, setup=None, undo=None, out_absent=True):
        if setup:
            setup()
        if out_absent:
            fresh_out(r)
        before = hashes(folder)
        try:
            rc, out, err = run_bytes(cmd)
        finally:
            if undo:
                undo()
        errs = stderr_lines(err)
        check(f"{name}: exit 2, one line naming it", rc == 2 and len(errs) == 1 and
              all(w.lower() in errs[0].lower() for w in words), f"rc {rc}: {err[-400:]}")
        after = hashes(folder)
        check(f"{name}: refused before rendering, nothing written",
              not test_lines(out) and after == before and
              (not out_absent or not r.out.exists()), out[-300:] + str(set(after) - set(before)))
        # What a run that was not refused left among the scenes would poison the next parts.
        for rel in set(after) - set(before):
            (folder / rel).unlink()
        for sub in ("failed", "out"):
            shutil.rmtree(folder / sub, ignore_errors=True)

    bounds = tmp / "bounds_bad.json"
    for i, (content, field) in enumerate([
            ({}, "techniques"), ({"techniques": 5}, "techniques"),
            ({"techniques": {"overdraw": 5}}, "overdraw"),
            ({"techniques": {"overdraw": [5]}}, "overdraw[0]"),
            ({"techniques": {"overdraw": [{"when": 5}]}}, "when"),
            ({"techniques": {"overdraw": [{"source": {"edge_rmse": 5}}]}}, "source")]):
        refused(f"--bounds {json.dumps(content)}",
                r.cmd("--bounds", str(bounds)), ["bounds_bad.json", field],
                lambda c=content: bounds.write_text(json.dumps(c)))
    # A technique the bounds file has no entry for cannot be judged by the exact check: the
    # test fails saying so (it used to pass with a WARN).
    bounds.write_text(json.dumps({"techniques": {"reference": [{"interior_max_abs": 0.0}]}}))
    p = r.run("--bounds", str(bounds))
    fails = [ln for ln in test_lines(p.stdout) if ln.startswith("FAIL ")]
    check("a technique without bounds fails its tests (cannot judge)",
          p.returncode == 1 and fails and len(fails) == len(test_lines(p.stdout))
          and "cannot judge" in p.stdout, p.stdout[-400:])
    results = r.out / "results.json"
    for content in ("[1, 2]", '{"tests": 5}', '{"tests": [5]}',
                    '{"tests": [{"id": 5, "status": "fail"}]}'):
        def put(c=content):
            r.out.mkdir(parents=True, exist_ok=True)
            results.write_text(c)
        put()
        refused(f"--rerun-failed with results.json {content}", r.cmd("--rerun-failed"),
                ["results.json", "tests"], out_absent=False)
        check(f"--rerun-failed with results.json {content}: left as it was",
              results.read_text() == content)
    for name, out in (("equal to", folder), ("inside", folder / "out"),
                      ("containing", folder.parent)):
        refused(f"--out {name} the scenes folder", base + ["--out", str(out)],
                ["--out", "scenes folder"])
        check(f"--out {name} the scenes folder: no folder made", name != "inside" or not out.exists())
    afile = tmp / "afile"
    afile.write_text("a file, not a folder")
    refused("--out under a regular file", base + ["--out", str(afile / "sub")],
            ["afile", "not a folder"])
    if Path("/proc/self").is_dir():
        refused("--out in /proc (takes no new file)",
                base + ["--out", "/proc/aa_regress_out"], ["/proc"])
        refused("--baselines in /proc with --update missing",
                r.cmd("--update", "missing", "--baselines", "/proc/aa_regress_bl"), ["/proc"])
    refused("--baselines under a regular file with --update force",
            r.cmd("--update", "force", "--baselines", str(afile / "bl")), ["afile", "not a folder"])
    fresh_out(r)
    p = r.run("--baselines", str(afile / "bl"))
    check("--baselines under a regular file without --update: only read, the run passes",
          p.returncode == 0, p.stdout[-400:] + p.stderr)
    fresh_out(r)
    rc, out, err = run_bytes(r.cmd("--filter", "nosuch/*"))
    check("a filter that matches nothing: exit 77 with a SKIP: line",
          rc == SKIP and any(ln.startswith("SKIP: aa_regress: ") for ln in (out + err).splitlines()),
          f"rc {rc}: {out[-300:]} {err[-300:]}")
    lists = folder / "regress.lists.json"
    lists.write_text(json.dumps({"skip": [{"test": "*", "reason": "testing a run of skips"}]}))
    try:
        rc, out, err = run_bytes(r.cmd())
    finally:
        lists.unlink()
    check("every test skipped: exit 77 with a SKIP: line giving a reason",
          rc == SKIP and any(ln.startswith("SKIP: aa_regress: ") and "testing a run of skips" in ln
                             for ln in err.splitlines()), f"rc {rc}: {out[-300:]} {err[-300:]}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--tries", type=int, default=20)
    ap.add_argument("--keep", action="store_true")
    ap.add_argument("--parts", default="all",
                    help="comma-separated parts to run (default all; for working on one part)")
    a = ap.parse_args()
    exe = str(Path(a.bin) / "aa_regress")
    if not os.access(exe, os.X_OK) or not os.access(Path(a.bin) / "overdraw", os.X_OK):
        print("SKIP: aa_regress or overdraw not built")
        return SKIP
    tmp = Path(tempfile.mkdtemp(prefix="aa-regress-test-"))
    try:
        folder = make_folder(tmp)
        backends = []
        for b in ("osmesa", "egl"):
            p = subprocess.run([str(Path(a.bin) / "aa_caps"), "--backend", b], capture_output=True)
            if p.returncode == 0:
                backends.append(b)
        if not backends:
            print("SKIP: no GL backend renders here")
            return SKIP
        ALL_BACKENDS[:] = backends
        r = Regress(exe, folder, tmp / "out", backends[0])
        bl = folder / "baselines"
        parts = {"correct": lambda: part_correct(r), "faults": lambda: part_faults(r),
                 "update": lambda: part_update(r, bl), "lists": lambda: part_lists(r),
                 "sigkill": lambda: part_sigkill(r, bl, a.tries), "bad": lambda: part_bad(r, bl),
                 "corrupt": lambda: part_corrupt(r, bl), "scenes": lambda: part_scenes(r),
                 "inputs": lambda: part_inputs(r, tmp)}
        chosen = list(parts) if a.parts == "all" else a.parts.split(",")
        for name in chosen:
            parts[name]()
    finally:
        if not a.keep:
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            print(f"kept {tmp}")
    print(f"{'FAILED' if failed else 'all passed'} ({failed} failed)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
