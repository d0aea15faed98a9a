#!/usr/bin/env python3
"""Stored images: the exact reference of each example scene, and per-renderer GL goldens.

  reference_images/ideal/<scene>.exr     refrast --mode exact of scenes/<scene>.json (float).
                                          Driver-independent: any change means the reference moved.
  reference_images/goldens/<key>/         GL outputs of the runs each sample declares
                                          (samples/<name>/sample.json, "goldens"), one folder per renderer
                                          and CPU vendor (llvmpipe differs by 1 LSB on edges
                                          between Intel and AMD), with manifest.json recording
                                          renderer, CPU vendor, GL version and the runs.

  goldens.py --bin build/bin --write      regenerate both (bash run.sh goldens)
  goldens.py --bin build/bin --check      compare; exit 0 pass, 1 drift, 77 nothing to compare
"""
import argparse
import json
import os
import re
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import aa_serve  # noqa: E402  one process per program, a child per run (start-up paid once)
import sample_folders  # noqa: E402  (which samples exist, and the goldens each declares)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
IDEAL = os.path.join(ROOT, "reference_images", "ideal")
GOLDENS = os.path.join(ROOT, "reference_images", "goldens")
SCENES = ["perspective", "wedges", "edge"]
SKIP = 77



def declared_runs():
    """(name, program, arguments) of every golden the sample folders declare (sample.json)."""
    return [(g["name"], program, [str(a) for a in g["args"]])
            for program, decl in sample_folders.discover().items()
            for g in decl.get("goldens", [])]


BACKENDS = ["osmesa", "egl"]
# Tolerances. Ideal: the reference is deterministic double arithmetic; 1e-6 leaves room only for
# the float32 storage (~6e-8 relative). Goldens: same renderer and CPU vendor should be
# bit-identical; 1/255 (+ half a step for float rounding of k/255) allows one 8-bit step.
IDEAL_FAIL = "1e-6"
GOLDEN_FAIL = "1.5/255"


def cpu_vendor():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("vendor_id"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown-cpu"


def key_for(renderer):
    slug = re.sub(r"[^a-z0-9]+", "-", renderer.lower()).strip("-")
    return f"{slug}__{cpu_vendor()}"


def run_sample(bindir, program, args, backend, out):
    p = aa_serve.run([os.path.join(bindir, program), "--backend", backend, "--out", out,
                      "--json", "--repeat", "1"] + args)
    if p.returncode == SKIP:
        return None, p.stderr.strip()
    if p.returncode != 0:
        raise SystemExit(f"goldens: {program} {' '.join(args)}: exit {p.returncode}: "
                         f"{p.stderr.strip()}")
    return json.loads(p.stdout.strip().splitlines()[-1]), ""


def compare(bindir, a, b, fail):
    p = aa_serve.run([os.path.join(bindir, "imgcompare"), a, b, "--fail", fail])
    if p.returncode == 2:
        raise SystemExit(f"goldens: imgcompare: {p.stderr.strip()}")
    return p.returncode == 0, p.stdout.strip().splitlines()[2:3]


def ideal(bindir, write, results):
    os.makedirs(IDEAL, exist_ok=True) if write else None
    for scene in SCENES:
        src = os.path.join(ROOT, "scenes", scene + ".json")
        stored = os.path.join(IDEAL, scene + ".exr")
        with tempfile.TemporaryDirectory() as tmp:
            fresh = os.path.join(tmp, scene + ".exr")
            p = aa_serve.run([os.path.join(bindir, "refrast"), "--scene", src, "--out", fresh])
            if p.returncode != 0:
                raise SystemExit(f"goldens: refrast {scene}: exit {p.returncode}: "
                                 f"{p.stderr.strip()}")
            if write:
                shutil.copyfile(fresh, stored + ".tmp")
                os.replace(stored + ".tmp", stored)
                print(f"wrote {os.path.relpath(stored, ROOT)}")
            else:
                ok, detail = compare(bindir, fresh, stored, IDEAL_FAIL)
                results.append((f"ideal {scene}", ok, detail))


def goldens(bindir, write, results):
    skipped = []
    runs = declared_runs()
    for backend in BACKENDS:
        with tempfile.TemporaryDirectory() as tmp:
            outs = {}
            for name, program, args in runs:
                out = os.path.join(tmp, f"{backend}_{name}.png")
                res, why = run_sample(bindir, program, args, backend, out)
                if res is None:
                    skipped.append(f"{backend} {name}: {why}")
                    continue
                outs[name] = (out, res)
            if not outs:
                continue
            renderer = next(iter(outs.values()))[1]["renderer"]
            folder = os.path.join(GOLDENS, key_for(renderer))
            manifest_path = os.path.join(folder, "manifest.json")
            if write:
                os.makedirs(folder, exist_ok=True)
                manifest = {"renderer": renderer, "cpu_vendor": cpu_vendor(), "runs": {}}
                if os.path.exists(manifest_path):
                    with open(manifest_path) as f:
                        manifest = json.load(f)
                for name, (out, res) in outs.items():
                    dest = os.path.join(folder, f"{backend}_{name}.png")
                    shutil.copyfile(out, dest + ".tmp.png")
                    os.replace(dest + ".tmp.png", dest)
                    program, args = next((p, a) for n, p, a in runs if n == name)
                    manifest["runs"][f"{backend}_{name}"] = {
                        "program": program, "args": args, "backend": backend}
                    print(f"wrote {os.path.relpath(dest, ROOT)}")
                with open(manifest_path + ".tmp", "w") as f:
                    json.dump(manifest, f, indent=1, sort_keys=True)
                    f.write("\n")
                os.replace(manifest_path + ".tmp", manifest_path)
            else:
                if not os.path.exists(manifest_path):
                    skipped.append(f"{backend}: no goldens for renderer '{renderer}' on "
                                   f"{cpu_vendor()} (bash run.sh goldens records them)")
                    continue
                for name, (out, res) in outs.items():
                    stored = os.path.join(folder, f"{backend}_{name}.png")
                    if not os.path.exists(stored):
                        skipped.append(f"{backend} {name}: not recorded for this renderer")
                        continue
                    ok, detail = compare(bindir, out, stored, GOLDEN_FAIL)
                    results.append((f"golden {backend} {name}", ok, detail))
    return skipped


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true")
    mode.add_argument("--check", action="store_true")
    a = ap.parse_args()
    results = []
    ideal(a.bin, a.write, results)
    skipped = goldens(a.bin, a.write, results)
    for s in skipped:
        print(f"SKIP  {s}")
    if a.write:
        return 0
    failed = 0
    for name, ok, detail in results:
        print(f"{'PASS' if ok else 'FAIL'}  {name} {' '.join(detail)}")
        failed += not ok
    print(f"{len(results) - failed} passed, {failed} failed, {len(skipped)} skipped")
    if failed:
        return 1
    return 0 if results else SKIP


if __name__ == "__main__":
    sys.exit(main())
