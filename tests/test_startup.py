#!/usr/bin/env python3
"""What issue 9's start-up work promises, checked by behaviour (no timings: those are in
scripts/startup_bench.py).

  linked      no program of build/bin has OpenImageIO or libOSMesa among its NEEDED libraries.
  on demand   with AA_IMAGE_CODEC naming a missing module, programs that touch no image file
              (--help, --caps, a --json run without --out, bad input) still succeed or refuse
              as before, while a run that writes an image fails with one line naming the module
              and leaves no file: the module is loaded on the first image, not at start.
  log         with AA_STARTUP_LOG, each program process appends one record with its fields.
  serve       `PROGRAM --serve` answers each request line in order: exit status and output as
              the program alone gives them, cwd and env applied, a bad request line answered
              with rc 2, a run past timeout_s killed and reported, non-UTF-8 output also sent
              as base64.

Usage: test_startup.py --bin BUILD/bin --source SOURCE_DIR
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

FAILURES = []


def check(name, ok, detail=""):
    print(f"{'PASS' if ok else 'FAIL'}  {name}{': ' + detail if detail and not ok else ''}")
    if not ok:
        FAILURES.append(name)


def run(cmd, env_add=None, cwd=None, stdin=None):
    env = dict(os.environ, **(env_add or {}))
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env,
                          cwd=cwd, input=stdin, timeout=300)


def not_linked(bindir):
    """No program links OpenImageIO or libOSMesa (the Catch2 test binaries may)."""
    for exe in sorted(bindir.iterdir()):
        if exe.name.startswith("test_") or not os.access(exe, os.X_OK) or exe.is_dir():
            continue
        p = run(["readelf", "-d", exe])
        needed = [l for l in p.stdout.splitlines() if "(NEEDED)" in l]
        bad = [l.split("[")[-1].rstrip("]") for l in needed
               if "OpenImageIO" in l or "OSMesa" in l]
        check(f"{exe.name} links neither OpenImageIO nor OSMesa", p.returncode == 0 and
              needed and not bad, ", ".join(bad) or p.stderr)


def on_demand(bindir, scene, work):
    missing = {"AA_IMAGE_CODEC": os.path.join(work, "no-such-module.so")}
    p = run([bindir / "accum_jitter", "--help"], missing)
    check("--help needs no image module", p.returncode == 0, p.stderr)
    p = run([bindir / "refrast", "--scene", scene, "--json", "--out", "x.png", "--bogus"],
            missing, cwd=work)
    check("bad input is refused before the module", p.returncode == 2, p.stderr)
    p = run([bindir / "accum_jitter", "--builtin", "edge", "--json", "--repeat", "1"], missing)
    if p.returncode == 77:  # no GL backend here: said, not counted as a pass
        print(f"SKIP  a --json run without --out needs no image module: {p.stderr.strip()}")
    else:
        check("a --json run without --out needs no image module", p.returncode == 0,
              f"exit {p.returncode}: {p.stderr}")
    p = run([bindir / "refrast", "--scene", scene, "--out", "x.png"], missing, cwd=work)
    lines = p.stderr.strip().splitlines()
    check("writing an image without the module: exit 1, one line naming it",
          p.returncode == 1 and len(lines) == 1 and "image I/O module" in p.stderr,
          f"exit {p.returncode}: {p.stderr!r}")
    check("... and no file", not os.path.exists(os.path.join(work, "x.png")))


def startup_log(bindir, work):
    log = os.path.join(work, "startup.log")
    for args in (["--help"], ["--no-such-flag"]):
        run([bindir / "imgcompare"] + args, {"AA_STARTUP_LOG": log})
    with open(log) as f:
        recs = [json.loads(line) for line in f]
    check("one start-up record per process", len(recs) == 2, f"{len(recs)} records")
    check("records name the program and hold the times",
          all(r.get("program") == "imgcompare" and
              all(isinstance(r.get(k), (int, float)) and r[k] >= 0
                  for k in ("pre_main_ms", "load_ms", "run_ms")) for r in recs), str(recs))


def serve(bindir, scene, slow_scene, work):
    sub = os.path.join(work, "served")
    os.mkdir(sub)
    requests = [
        {"args": ["--scene", scene, "--out", "s.png", "--json"], "cwd": sub,
         "env": {"AA_THREADS": "2"}},
        {"args": ["--no-such-flag"]},
        "this is not json",
        {"args": ["--scene", scene, "--out", "t.png"], "oops": 1},
        # 1024 samples per pixel on 192 x 128 pixels: 0.77 s measured on one core, 8x the limit.
        {"args": ["--scene", slow_scene, "--out", os.path.join(sub, "big.exr"), "--mode",
                  "emulate", "--samples-grid", "32", "--threads", "1"], "timeout_s": 0.1},
        {"args": ["--scene", os.path.join(work, "\u00e9\xff.json"), "--out", "u.png"]},
    ]
    text = "".join((r if isinstance(r, str) else json.dumps(r)) + "\n" for r in requests)
    raw = text.encode("utf-8")
    p = subprocess.run([str(bindir / "refrast"), "--serve"], input=raw, capture_output=True,
                       timeout=300)
    answers = [json.loads(line) for line in p.stdout.decode().splitlines()]
    check("one answer per request line, server exits 0", len(answers) == len(requests) and
          p.returncode == 0, f"{len(answers)} answers, exit {p.returncode}")
    if len(answers) != len(requests):
        return
    a = answers[0]
    j = json.loads(a["stdout"].strip().splitlines()[-1]) if a["rc"] == 0 else {}
    check("a run in its cwd with its env", a["rc"] == 0 and os.path.isfile(
        os.path.join(sub, "s.png")) and j.get("threads") == 2, json.dumps(a)[:300])
    alone = run([bindir / "refrast", "--scene", scene, "--out", "a.png"], cwd=sub)
    with open(os.path.join(sub, "s.png"), "rb") as f1, open(os.path.join(sub, "a.png"), "rb") as f2:
        check("served and alone write the same bytes", alone.returncode == 0 and
              f1.read() == f2.read())
    check("bad flag: exit 2 and the program's own line", answers[1]["rc"] == 2 and
          answers[1]["stderr"].startswith("refrast: "), json.dumps(answers[1]))
    check("a line that is not JSON: rc 2, said why", answers[2]["rc"] == 2 and
          "bad request" in answers[2]["stderr"], json.dumps(answers[2]))
    check("an unknown request field: rc 2, named", answers[3]["rc"] == 2 and
          "oops" in answers[3]["stderr"], json.dumps(answers[3]))
    check("past timeout_s: killed, timed_out", answers[4]["timed_out"] is True and
          answers[4]["rc"] == 128 + 9, json.dumps(answers[4])[:300])
    check("... and its output file is not left", not os.path.exists(os.path.join(sub, "big.exr")))
    # The program escapes non-ASCII bytes (one printable ASCII line): the answer carries it.
    a = answers[5]
    check("a non-ASCII file name comes back as the program escaped it",
          a["rc"] == 2 and "\\xc3\\xa9\\xc3\\xbf" in a["stderr"], json.dumps(a))


def pool(bindir, scene, work):
    """Under CTest the run has a pool of socket servers ($AA_SERVE_POOL): it must answer, or
    every client silently starts servers of its own and the pool is dead weight."""
    if not os.environ.get("AA_SERVE_POOL"):
        print("SKIP  pool: no $AA_SERVE_POOL (run under CTest to check the pool)")
        return
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
    import aa_serve
    sock = aa_serve.pool_socket(str(bindir / "refrast"))
    check("the pool has a refrast server", sock is not None, os.environ["AA_SERVE_POOL"])
    if sock is None:
        return
    server = aa_serve.Server(bindir / "refrast")
    try:
        p = server.run(["--scene", scene, "--out", "p.png"], cwd=work, timeout=60)
        check("the pool's server (the module loaded) answers and writes the image",
              server._sock is not None and
              p.returncode == 0 and os.path.isfile(os.path.join(work, "p.png")), p.stderr)
    finally:
        server.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    a = ap.parse_args()
    bindir = Path(a.bin).resolve()
    scene = str(Path(a.source).resolve() / "scenes" / "edge.json")
    with tempfile.TemporaryDirectory(prefix="aa_startup.") as work:
        not_linked(bindir)
        on_demand(bindir, scene, work)
        startup_log(bindir, work)
        serve(bindir, scene, scene.replace("edge.json", "perspective.json"), work)
        pool(bindir, scene, work)
    print(f"{len(FAILURES)} failed" if FAILURES else "all passed")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
