#!/usr/bin/env python3
"""aa-suite's speed-against-error report.

    python3 scripts/report.py --bin build/bin --out out [--quick] [--backends osmesa,egl]

Every sample declares the runs it wants in samples/<name>/sweep.json (format below); this script
runs each of them on every backend, collects the one-line --json results, and writes
OUT/report/: results.csv, results.json, plots (gnuplot), img/ and index.html. It also runs the
two studies into OUT/report/ (tools/pattern_study: pattern_study.csv/json, rules.csv;
tools/flicker_study: flicker_study.csv/json, flicker_frames.csv, plotted as flicker_peak.png;
tiny versions with --quick, none with --no-studies) and gives each a section of the page.
A run that exits 77 (capability missing) is recorded as skipped with its stderr reason; any other
failure is an error: the report is still written, and the script exits 1.

sweep.json (a new sample adds rows to the report by adding this file, nothing else):
  {
    "program": "accum_jitter",            # binary in --bin
    "title": "...", "description": "...", # optional, for the page
    "scenes": ["perspective", "x.json"],  # built-in names, or scene files relative to sweep.json
    "axes": {"--samples": [1, 2, 4], "--pattern": ["book", "rooks"]},
                                          # every combination is run; the FIRST axis is the
                                          # quality knob (a line through its values in the plots)
    "fixed": {"--filter": "box"},         # optional: flags given to every run
    "exclude": [{"--pattern": "book", "--samples": [1, 32]}],
                                          # optional: a combination matching every key of one
                                          # entry is dropped (a list = any of; "scene" and
                                          # "backend" may be keys too)
    "include": [{"--samples": 1, "--pattern": "grid"}],
                                          # optional: extra combinations (missing axes take the
                                          # axis' first value), run after the product
    "series": ["--pattern"],              # optional: axes that split plot lines (default: all
                                          # axes but the first)
    "repeat": 5,                          # optional: --repeat of each run (default 5)
    "showcase": {"scene": "perspective", "--samples": 16},
                                          # the run whose aliased / antialiased / reference /
                                          # diff images the page shows side by side; an axis
                                          # not named, or a value not swept, takes the nearest
                                          # swept value
    "quick": {"scenes": [...], "axes": {"--samples": [1, 4]}, "repeat": 2},
                                          # --quick: "axes" is merged axis by axis, every other
                                          # key replaces the full-run one
    "comment": "..."                      # optional, ignored: why the sweep is shaped so
  }
A flag whose value is true is passed bare (a switch); false or null leaves it out.
"""

import argparse
import csv
import datetime
import html
import io
import itertools
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import aa_serve

SCRIPT_DIR = Path(__file__).resolve().parent
DEFAULT_SAMPLES_DIR = SCRIPT_DIR.parent / "samples"
# Edge-RMSE levels for the "fastest technique that reaches it" table. 0.1 is roughly what a
# 2-sample pattern leaves on a slanted edge, 0.005 is below one 8-bit step of RMSE (1/255 = 0.0039
# is the floor an RGBA8 result can reach), so the list spans "barely antialiased" to "converged".
DEFAULT_THRESHOLDS = [0.1, 0.05, 0.02, 0.01, 0.005]
# Log-log plots cannot show 0; an exact match is drawn at this floor (well below 1/255).
PLOT_ERROR_FLOOR = 1e-5
SWEEP_KEYS = {"program", "title", "description", "scenes", "axes", "fixed", "exclude", "include",
              "series", "repeat", "showcase", "quick", "comment"}
QUICK_KEYS = SWEEP_KEYS - {"program", "title", "description", "quick", "comment"}
IMAGE_FLAGS = {"out": "--out", "ref": "--ref-out", "diff": "--diff-out", "aliased": "--aliased-out"}


# The sample servers of the current sweep (aa_serve.Servers), or None: each run its own process.
SERVERS = None

UMASK = os.umask(0)
os.umask(UMASK)


class BadSweep(Exception):
    """A sweep.json that cannot be used; the message is one line naming file and field."""


# ------------------------------------------------------------------------------------------------
# Small helpers


def write_atomically(path, data):
    """Writes bytes or text to `path` via a temporary in the same folder and os.replace, so a
    reader never sees half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8")
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o666 & ~UMASK)  # mkstemp makes 0600; give what open() would have
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def fmt_value(v):
    if isinstance(v, bool):
        return "on" if v else "off"
    return str(v)


def safe_name(text):
    return "".join(c if c.isalnum() or c in "-_.=" else "-" for c in text)


def num(x):
    """A finite float, or None (JSON null, inf, nan, missing)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def fmt_num(x, digits=5):
    x = num(x)
    if x is None:
        return ""
    return f"{x:.{digits}g}"


def dig(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


# ------------------------------------------------------------------------------------------------
# Sweeps


def _check_flag(origin, field, flag):
    if not isinstance(flag, str) or not flag.startswith("--"):
        raise BadSweep(f"{origin}: {field}: expected a flag like \"--samples\", got {flag!r}")


def _check_values(origin, field, values):
    if not isinstance(values, list) or not values:
        raise BadSweep(f"{origin}: {field}: expected a non-empty list")
    for v in values:
        if not isinstance(v, (str, int, float, bool)):
            raise BadSweep(f"{origin}: {field}: values must be strings, numbers or booleans")


def load_sweep(path, quick):
    """Reads and validates one sweep.json; returns its effective form (quick merged in)."""
    origin = str(path)
    try:
        raw = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise BadSweep(f"{origin}: cannot read JSON: {e}".replace("\n", " "))
    if not isinstance(raw, dict):
        raise BadSweep(f"{origin}: expected a JSON object")
    unknown = sorted(set(raw) - SWEEP_KEYS)
    if unknown:
        raise BadSweep(f"{origin}: unknown key {unknown[0]!r} (known: {', '.join(sorted(SWEEP_KEYS))})")
    s = dict(raw)
    if quick and "quick" in raw:
        q = raw["quick"]
        if not isinstance(q, dict):
            raise BadSweep(f"{origin}: quick: expected an object")
        bad = sorted(set(q) - QUICK_KEYS)
        if bad:
            raise BadSweep(f"{origin}: quick.{bad[0]}: not allowed here")
        for k, v in q.items():
            if k == "axes":
                if not isinstance(v, dict):
                    raise BadSweep(f"{origin}: quick.axes: expected an object")
                merged = dict(raw.get("axes", {}))
                for flag, values in v.items():
                    if flag not in merged:
                        raise BadSweep(f"{origin}: quick.axes.{flag}: not an axis of the full sweep")
                    merged[flag] = values
                s["axes"] = merged
            else:
                s[k] = v
    s.pop("quick", None)
    s.pop("comment", None)

    if not isinstance(s.get("program"), str) or not s["program"]:
        raise BadSweep(f"{origin}: program: expected the binary's name")
    _check_values(origin, "scenes", s.get("scenes"))
    if not all(isinstance(x, str) for x in s["scenes"]):
        raise BadSweep(f"{origin}: scenes: expected names or .json paths")
    axes = s.get("axes", {})
    if not isinstance(axes, dict):
        raise BadSweep(f"{origin}: axes: expected an object of flag -> list of values")
    for flag, values in axes.items():
        _check_flag(origin, "axes", flag)
        _check_values(origin, f"axes.{flag}", values)
    fixed = s.get("fixed", {})
    if not isinstance(fixed, dict):
        raise BadSweep(f"{origin}: fixed: expected an object of flag -> value")
    for flag, v in fixed.items():
        _check_flag(origin, "fixed", flag)
        if flag in axes:
            raise BadSweep(f"{origin}: fixed.{flag}: also an axis")
        _check_values(origin, f"fixed.{flag}", [v])
    for key in ("exclude", "include"):
        entries = s.get(key, [])
        if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
            raise BadSweep(f"{origin}: {key}: expected a list of objects")
        for i, e in enumerate(entries):
            for flag in e:
                if key == "exclude" and flag in ("scene", "backend"):
                    continue
                if flag not in axes:
                    raise BadSweep(f"{origin}: {key}[{i}].{flag}: not an axis")
    series = s.get("series", list(axes)[1:])
    if not isinstance(series, list) or any(f not in axes for f in series):
        raise BadSweep(f"{origin}: series: expected a list of axes")
    repeat = s.get("repeat", 5)
    if not isinstance(repeat, int) or isinstance(repeat, bool) or not 1 <= repeat <= 1000:
        raise BadSweep(f"{origin}: repeat: expected an integer in [1, 1000]")
    showcase = s.get("showcase", {})
    if not isinstance(showcase, dict):
        raise BadSweep(f"{origin}: showcase: expected an object")

    return {
        "file": origin,
        "dir": str(Path(path).resolve().parent),
        "program": s["program"],
        "title": s.get("title", s["program"]),
        "description": s.get("description", ""),
        "scenes": list(s["scenes"]),
        "axes": {f: list(v) for f, v in axes.items()},
        "fixed": dict(fixed),
        "exclude": list(s.get("exclude", [])),
        "include": list(s.get("include", [])),
        "series": list(series),
        "knob": next(iter(axes), None),
        "repeat": repeat,
        "showcase": showcase,
    }


def load_sweeps(samples_dir, quick):
    files = sorted(Path(samples_dir).glob("*/sweep.json"))
    sweeps = [load_sweep(f, quick) for f in files]
    names = [s["program"] for s in sweeps]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise BadSweep(f"{samples_dir}: program {dup[0]!r} is declared by two sweep.json files")
    return sweeps


def _matches(entry, combo, scene, backend):
    for key, want in entry.items():
        have = scene if key == "scene" else backend if key == "backend" else combo.get(key)
        wants = want if isinstance(want, list) else [want]
        if have not in wants:
            return False
    return True


def combinations(sweep, scene, backend):
    """The sweep's combinations (dicts flag -> value, in axis order) for one scene/backend."""
    axes = sweep["axes"]
    out = []
    for values in itertools.product(*axes.values()):
        combo = dict(zip(axes, values))
        if not any(_matches(e, combo, scene, backend) for e in sweep["exclude"]):
            out.append(combo)
    for extra in sweep["include"]:
        combo = {f: extra.get(f, vals[0]) for f, vals in axes.items()}
        if combo not in out:
            out.append(combo)
    return out


def _nearest(value, choices):
    if value in choices:
        return value
    if num(value) is not None and all(num(c) is not None for c in choices):
        return min(choices, key=lambda c: (abs(math.log(max(c, 1e-9)) - math.log(max(value, 1e-9))),
                                           choices.index(c)))
    return choices[0]


def showcase_of(sweep, combos_by_scene):
    """(scene, combo) of the showcase run: the declared one, or the closest swept one."""
    want = sweep["showcase"]
    scene = want.get("scene")
    scene = scene if scene in combos_by_scene else sweep["scenes"][0]
    combos = combos_by_scene[scene]
    if not combos:
        return None
    target = {f: _nearest(want.get(f, vals[0]), vals) for f, vals in sweep["axes"].items()}

    def distance(c):  # axes in order of importance: the first decides first
        return [0 if c[f] == target[f] else 1 for f in sweep["axes"]]

    return scene, min(combos, key=distance)


def settings_text(flags):
    return " ".join(f"{f.lstrip('-')}={fmt_value(v)}" for f, v in flags)


def plan_runs(sweeps, backends):
    """Every run of the report, in a fixed order: backend, sample, scene, combination."""
    runs = []
    used_names = set()
    for backend in backends:
        for sw in sweeps:
            combos_by_scene = {sc: combinations(sw, sc, backend) for sc in sw["scenes"]}
            show = showcase_of(sw, combos_by_scene)
            for scene in sw["scenes"]:
                for combo in combos_by_scene[scene]:
                    flags = list(combo.items()) + list(sw["fixed"].items())
                    settings = settings_text(flags)
                    scene_label = Path(scene).stem if scene.endswith(".json") else scene
                    stem = safe_name(f"{sw['program']}-{backend}-{scene_label}-"
                                     + "_".join(f"{f.lstrip('-')}{fmt_value(v)}" for f, v in flags))
                    name, k = stem, 2
                    while name in used_names:
                        name, k = f"{stem}-{k}", k + 1
                    used_names.add(name)
                    runs.append({
                        "index": len(runs) + 1,
                        "sample": sw["program"],
                        "backend": backend,
                        "scene": scene_label,
                        "scene_arg": scene,
                        "flags": flags,
                        "settings": settings,
                        "repeat": sw["repeat"],
                        "showcase": show == (scene, combo),
                        "image_stem": name,
                    })
    return runs


# ------------------------------------------------------------------------------------------------
# Running


def run_command(run, sweep, bin_dir, img_dir):
    prog = Path(bin_dir) / run["sample"]
    cmd = [str(prog), "--backend", run["backend"]]
    scene = run["scene_arg"]
    if scene.endswith(".json"):
        cmd += ["--scene", str(Path(sweep["dir"]) / scene)]
    else:
        cmd += ["--builtin", scene]
    cmd += ["--json", "--repeat", str(run["repeat"])]
    for flag, v in run["flags"]:
        if v is True:
            cmd.append(flag)
        elif v is not False and v is not None:
            cmd += [flag, str(v)]
    images = {"out": f"img/{run['image_stem']}.png"}
    if run["showcase"]:
        for kind in ("ref", "diff", "aliased"):
            images[kind] = f"img/{run['image_stem']}.{kind}.png"
    for kind, rel in images.items():
        cmd += [IMAGE_FLAGS[kind], str(img_dir.parent / rel)]
    return cmd, images


def children_cpu_s():
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def last_line(text):
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    return lines[-1] if lines else ""


def parse_result_line(stdout):
    for line in reversed(stdout.splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                j = json.loads(line)
            except ValueError:
                continue
            if isinstance(j, dict):
                return j
    return None


def execute(run, sweep, bin_dir, report_dir, timeout):
    """Runs one combination; returns the run dict completed with status, reason, result."""
    rec = dict(run)
    rec["flags"] = [[f, v] for f, v in run["flags"]]
    prog = Path(bin_dir) / run["sample"]
    rec.update(status="error", reason="", result=None, images={}, wall_s=0.0, cpu_s=0.0)
    if not prog.is_file() or not os.access(prog, os.X_OK):
        rec["reason"] = f"program not built: {prog}"
        return rec
    cmd, images = run_command(run, sweep, bin_dir, report_dir / "img")
    rec["command"] = " ".join(cmd)
    t0 = time.monotonic()
    cpu0 = children_cpu_s()
    try:
        if SERVERS is not None:  # one process per sample, a fresh child per run (aa_serve.py)
            p = SERVERS.run(cmd[0], cmd[1:], timeout=timeout)
        else:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                               stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        rec["wall_s"] = round(time.monotonic() - t0, 3)
        rec["reason"] = f"timed out after {timeout} s"
        return rec
    except OSError as e:
        rec["reason"] = f"cannot start {prog}: {e}"
        return rec
    rec["wall_s"] = round(time.monotonic() - t0, 3)
    # CPU seconds of the run (user + system, all threads): with runs one after another the
    # difference belongs to this child. On a shared machine it tells what the run costs where
    # wall time only tells how busy the neighbours were.
    rec["cpu_s"] = round(getattr(p, "cpu_s", None) or (children_cpu_s() - cpu0), 3)
    stderr_line = last_line(p.stderr)
    if p.returncode == 77:
        rec["status"] = "skipped"
        rec["reason"] = stderr_line[len("SKIP: "):] if stderr_line.startswith("SKIP: ") else (
            stderr_line or "exit 77 (capability missing)")
        return rec
    if p.returncode != 0:
        rec["reason"] = f"exit {p.returncode}: {stderr_line}" if stderr_line else f"exit {p.returncode}"
        return rec
    result = parse_result_line(p.stdout)
    if result is None:
        rec["reason"] = "exit 0 but no JSON result line on stdout"
        return rec
    rec["status"] = "ok"
    rec["result"] = result
    rec["images"] = {k: rel for k, rel in images.items() if (report_dir / rel).is_file()}
    missing = sorted(set(images) - set(rec["images"]))
    if missing:
        rec["status"] = "error"
        rec["reason"] = "image not written: " + ", ".join(IMAGE_FLAGS[k] for k in missing)
    return rec


def progress_line(rec, total):
    width = len(str(total))
    head = f"[{rec['index']:>{width}}/{total}] {rec['sample']} {rec['backend']} {rec['scene']} {rec['settings']}"
    if rec["status"] == "ok":
        r = rec["result"]
        return (f"{head}: {fmt_num(r.get('frame_ms'), 4)} ms, edge rmse "
                f"{fmt_num(dig(r, 'metrics', 'edge', 'rmse'), 4)}  ({rec['wall_s']:.1f} s, "
                f"cpu {rec.get('cpu_s', 0):.1f} s)")
    word = "SKIP" if rec["status"] == "skipped" else "ERROR"
    return f"{head}: {word} ({rec['reason']})"


def default_backend_first(backends, sweeps, bin_dir):
    """Asks the first built program for its default backend (--caps without --backend) and
    moves that backend to the front; keeps the given order when the probe tells nothing."""
    for sw in sweeps:
        prog = Path(bin_dir) / sw["program"]
        if not prog.is_file():
            continue
        try:
            p = subprocess.run([str(prog), "--caps", "--json"], capture_output=True, text=True,
                               timeout=60, stdin=subprocess.DEVNULL)
        except (OSError, subprocess.TimeoutExpired):
            return backends
        j = parse_result_line(p.stdout) if p.returncode == 0 else None
        default = j.get("backend") if isinstance(j, dict) else None
        if default in backends:
            return [default] + [b for b in backends if b != default]
        return backends
    return backends


def run_tool(cmd, outputs, timeout):
    """Runs one tool program (perf_targets, a study); returns {status, reason, wall_s}.
    "ok": exit 0 and every path in `outputs` exists; "skipped": exit 77, reason the last
    stderr line without its "SKIP: "; "error": anything else, with the reason."""
    if not Path(cmd[0]).is_file():
        return {"status": "error", "reason": f"program not built: {cmd[0]}", "wall_s": 0.0}
    t0 = time.monotonic()
    try:
        p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True,
                           timeout=timeout, stdin=subprocess.DEVNULL)
        rc, err = p.returncode, last_line(p.stderr)
    except subprocess.TimeoutExpired:
        rc, err = None, f"timed out after {timeout} s"
    wall_s = round(time.monotonic() - t0, 2)
    if rc == 0 and all(Path(f).is_file() for f in outputs):
        return {"status": "ok", "reason": "", "wall_s": wall_s}
    if rc == 77:
        return {"status": "skipped",
                "reason": err[len("SKIP: "):] if err.startswith("SKIP: ") else err,
                "wall_s": wall_s}
    return {"status": "error", "reason": err if rc is None else f"exit {rc}: {err}",
            "wall_s": wall_s}


def tool_progress(what, entry):
    print(f"{what}: {entry['status']}" + (f" ({entry['reason']})" if entry["reason"] else "")
          + f"  ({entry['wall_s']:.1f} s)", flush=True)


def run_perf_targets(bin_dir, report_dir, backends, quick, timeout):
    """Runs tools/perf_targets per backend; returns [{backend, status, reason, file, wall_s}]."""
    prog = Path(bin_dir) / "perf_targets"
    out = []
    if not prog.is_file():
        return [{"backend": b, "status": "error", "reason": f"program not built: {prog}",
                 "file": None} for b in backends]
    for b in backends:
        rel = f"perf_{b}.json"
        cmd = [str(prog), "--backend", b, "--json", str(report_dir / rel)]
        if quick:  # small enough for the one-minute budget; ratios still mean the same thing
            cmd += ["--size", "256", "--triangles", "250", "--passes", "8", "--memory-passes", "64"]
        r = run_tool(cmd, [report_dir / rel], timeout)
        entry = {"backend": b, "status": r["status"], "reason": r["reason"],
                 "file": rel if r["status"] == "ok" else None, "wall_s": r["wall_s"]}
        tool_progress(f"[perf] perf_targets {b}", entry)
        out.append(entry)
    return out


# ------------------------------------------------------------------------------------------------
# results.csv

CSV_COLUMNS = [
    "technique", "sample", "backend", "renderer", "scene", "settings", "samples",
    "frame_ms", "frame_ms_min", "frame_ms_max",
    "rmse_all", "max_abs_all", "psnr_all", "rmse_edge", "max_abs_edge", "psnr_edge",
    "reference", "prediction_pass", "prediction_fraction_within", "prediction_max_abs",
    "status", "reason", "image",
]


def csv_row(rec):
    r = rec.get("result") or {}
    times = [t for t in (num(x) for x in r.get("frame_ms_all", []) or []) if t is not None]
    pred = r.get("prediction") if isinstance(r.get("prediction"), dict) else None
    m = lambda part, key: fmt_num(dig(r, "metrics", part, key), 6)
    return {
        "technique": r.get("technique", rec["sample"]),
        "sample": rec["sample"],
        "backend": rec["backend"],
        "renderer": r.get("renderer", ""),
        "scene": rec["scene"],
        "settings": rec["settings"],
        "samples": r.get("samples", ""),
        "frame_ms": fmt_num(r.get("frame_ms"), 6),
        "frame_ms_min": fmt_num(min(times), 6) if times else "",
        "frame_ms_max": fmt_num(max(times), 6) if times else "",
        "rmse_all": m("all", "rmse"), "max_abs_all": m("all", "max_abs"), "psnr_all": m("all", "psnr"),
        "rmse_edge": m("edge", "rmse"), "max_abs_edge": m("edge", "max_abs"),
        "psnr_edge": m("edge", "psnr"),
        "reference": r.get("reference", ""),
        "prediction_pass": "" if pred is None else ("yes" if pred.get("pass") else "no"),
        "prediction_fraction_within": "" if pred is None else fmt_num(pred.get("fraction_within"), 6),
        "prediction_max_abs": "" if pred is None else fmt_num(pred.get("max_abs"), 6),
        "status": rec["status"],
        "reason": rec["reason"],
        "image": rec.get("images", {}).get("out", ""),
    }


def write_csv(path, records):
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    for rec in records:
        w.writerow(csv_row(rec))
    write_atomically(path, buf.getvalue())


# ------------------------------------------------------------------------------------------------
# Plots


def point(rec):
    """(frame_ms, edge_rmse) of an ok run, or None."""
    if rec["status"] != "ok":
        return None
    ms = num(rec["result"].get("frame_ms"))
    err = num(dig(rec["result"], "metrics", "edge", "rmse"))
    if ms is None or err is None or ms <= 0:
        return None
    return ms, err


def judged_exactly(rec):
    """True for runs judged against the exact box reference. Runs with a wider filter (tent,
    gaussian) are judged against the filtered reference, a different target image, so they are
    plotted but take no part in the Pareto front or the per-level table."""
    return (rec.get("result") or {}).get("reference", "exact-box") == "exact-box"


def pareto_front(recs):
    """The runs no other run beats in both frame time and edge RMSE, fastest first (runs
    judged against the exact reference only)."""
    pts = sorted(((point(r) + (r["index"],)), r) for r in recs if point(r) and judged_exactly(r))
    front, best = [], math.inf
    for (ms, err, _), r in pts:
        if err < best:
            front.append(r)
            best = err
    return front


def gnuplot_terminal():
    exe = shutil.which("gnuplot")
    if not exe:
        return None, None
    for term in ("pngcairo", "png"):
        try:
            p = subprocess.run([exe, "-e", f"set terminal {term}"], capture_output=True, timeout=30,
                               stdin=subprocess.DEVNULL)
        except (OSError, subprocess.TimeoutExpired):
            return None, None
        if p.returncode == 0:
            return exe, term
    return None, None


def gp_str(text):
    return "'" + str(text).replace("'", "''") + "'"


def series_key(rec, sweep):
    flags = dict((f, v) for f, v in rec["flags"])
    return (rec["sample"],) + tuple(f"{f.lstrip('-')}={fmt_value(flags.get(f))}" for f in sweep["series"])


def plot_groups(records):
    """(scene, backend) pairs with at least one plottable run, in first-run order."""
    groups = {}
    for rec in records:
        if point(rec):
            groups.setdefault((rec["scene"], rec["backend"]), []).append(rec)
    return groups


def run_gnuplot(exe, lines, path):
    """Runs gnuplot on `lines` (the first one setting the terminal) with its output set to a
    temporary next to `path`, then moves that into place; returns an error text or None."""
    tmp = path.with_name("." + path.name + ".tmp")
    script = "\n".join([lines[0], "set output " + gp_str(str(tmp)), *lines[1:]]) + "\n"
    p = subprocess.run([exe], input=script, capture_output=True, text=True, timeout=60)
    if p.returncode != 0 or not tmp.is_file():
        try:
            tmp.unlink()
        except OSError:
            pass
        return last_line(p.stderr) or f"gnuplot exit {p.returncode}"
    os.replace(tmp, path)
    return None


def write_plot(exe, term, path, title, recs, sweeps_by_name):
    series = {}
    for rec in recs:
        series.setdefault(series_key(rec, sweeps_by_name[rec["sample"]]), []).append(rec)
    lines = [
        f"set terminal {term} size 960,640 noenhanced" + (" font ',10'" if term == "pngcairo" else ""),
        "set title " + gp_str(title),
        "set logscale xy",
        "set xlabel 'frame time, ms (median; bars: min-max)'",
        "set ylabel 'edge RMSE vs reference (exact box unless named)'",
        "set grid xtics ytics mxtics mytics",
        "set key outside right top",
        "set rmargin 34",
    ]
    plots = []
    for i, (key, rs) in enumerate(series.items()):
        # Points along the quality knob in the sweep's order.
        sw = sweeps_by_name[rs[0]["sample"]]
        knob = sw["knob"]
        order = sw["axes"].get(knob, [])

        def knob_pos(r):
            v = dict((f, x) for f, x in r["flags"]).get(knob)
            return order.index(v) if v in order else len(order)

        lines.append(f"$s{i} << EOD")
        for r in sorted(rs, key=lambda r: (knob_pos(r), r["index"])):
            ms, err = point(r)
            times = [t for t in (num(x) for x in r["result"].get("frame_ms_all", [])) if t]
            lines.append(f"{ms:.6g} {max(err, PLOT_ERROR_FLOOR):.6g} "
                         f"{min(times or [ms]):.6g} {max(times or [ms]):.6g}")
        lines.append("EOD")
        label = " ".join(key)
        kinds = sorted({r["result"].get("reference", "exact-box") for r in rs} - {"exact-box"})
        if kinds:
            label += " (vs " + ", ".join(kinds) + ")"
        plots.append(f"$s{i} using 1:2:3:4 with xerrorbars pt {i % 13 + 1} lc {i + 1} notitle")
        plots.append(f"$s{i} using 1:2 with linespoints pt {i % 13 + 1} lc {i + 1} "
                     f"title {gp_str(label)}")
    front = pareto_front(recs)
    lines.append("$front << EOD")
    for r in front:
        ms, err = point(r)
        lines.append(f"{ms:.6g} {max(err, PLOT_ERROR_FLOOR):.6g}")
    lines.append("EOD")
    plots.append("$front using 1:2 with steps lw 2 dt 2 lc rgb 'black' title 'Pareto front'")
    plots.append("$front using 1:2 with points pt 6 ps 2.2 lw 2 lc rgb 'black' notitle")
    lines.append("plot " + ", \\\n     ".join(plots))
    return run_gnuplot(exe, lines, path)


def write_plots(report_dir, records, sweeps):
    """Writes plot_<scene>_<backend>.png files; returns {(scene, backend): rel path or error}."""
    exe, term = gnuplot_terminal()
    by_name = {s["program"]: s for s in sweeps}
    out = {}
    for (scene, backend), recs in plot_groups(records).items():
        if not exe:
            out[(scene, backend)] = ("error", "gnuplot with a png terminal not found")
            continue
        rel = f"plot_{safe_name(scene)}_{safe_name(backend)}.png"
        err = write_plot(exe, term, report_dir / rel,
                         f"{scene} on {backend}: edge error against frame time", recs, by_name)
        out[(scene, backend)] = ("error", err) if err else ("ok", rel)
    return out


# ------------------------------------------------------------------------------------------------
# index.html

CSS = """
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 13px; }
th, td { border: 1px solid #bbb; padding: 2px 6px; text-align: left; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
tr.skipped td { color: #888; } tr.error td { background: #fdd; } tr.front td { background: #efe; }
/* One row of four images that shrinks to the window (at most 2x pixels): a fixed row of
   4 x 384 px plus gaps overflowed a 1400 px window and cut the diff column. */
.showcase { display: grid; grid-template-columns: repeat(4, minmax(0, max-content)); gap: 12px; }
.showcase figure { min-width: 0; }
.showcase img.px { max-width: 100%; height: auto; }
.plots { display: flex; flex-wrap: wrap; gap: 12px; }
figure { margin: 0; } figcaption { font-size: 12px; text-align: center; }
img.plot { width: 640px; }
img.px { image-rendering: pixelated; border: 1px solid #999; }
.pass { color: #070; font-weight: bold; } .fail { color: #b00; font-weight: bold; }
code { font-size: 12px; }
"""


def esc(x):
    return html.escape("" if x is None else str(x))


def td_num(x, digits=4):
    return f'<td class="n">{esc(fmt_num(x, digits))}</td>'


def img_tag(rel, alt, width=None, height=None, scale=2):
    size = ""
    if width and height:
        size = f' width="{int(width) * scale}" height="{int(height) * scale}"'
    return f'<img class="px" src="{esc(rel)}" alt="{esc(alt)}"{size}>'


def html_showcase(sweep, records):
    parts = []
    for rec in records:
        if rec["sample"] != sweep["program"] or not rec["showcase"] or rec["status"] != "ok":
            continue
        r = rec["result"]
        w, h = r.get("width"), r.get("height")
        scale = 2 if (w or 0) <= 256 else 1  # small windows: show the pixels
        parts.append(f"<p>{esc(rec['backend'])} ({esc(r.get('renderer', ''))}), scene "
                     f"<b>{esc(rec['scene'])}</b>, {esc(rec['settings'])}: "
                     f"{esc(fmt_num(r.get('frame_ms'), 4))} ms, edge RMSE "
                     f"{esc(fmt_num(dig(r, 'metrics', 'edge', 'rmse'), 4))}</p>")
        parts.append('<div class="showcase">')
        captions = [("aliased", "aliased (1 sample, pixel centre)"), ("out", "antialiased"),
                    ("ref", f"reference ({r.get('reference', '')})"),
                    ("diff", "|antialiased - reference| heatmap")]
        for kind, cap in captions:
            if kind in rec["images"]:
                parts.append(f"<figure>{img_tag(rec['images'][kind], cap, w, h, scale)}"
                             f"<figcaption>{esc(cap)}</figcaption></figure>")
        parts.append("</div>")
    if not parts:
        return "<p>No showcase run succeeded.</p>"
    return "\n".join(parts)


def html_run_table(recs, fronts):
    rows = ["<table><tr><th>#</th><th>backend</th><th>scene</th><th>settings</th><th>spp</th>"
            "<th>frame ms</th><th>min-max</th><th>edge RMSE</th><th>edge max</th>"
            "<th>edge PSNR</th><th>all RMSE</th><th>all PSNR</th><th>prediction</th>"
            "<th>status</th><th>image</th></tr>"]
    for rec in recs:
        r = rec.get("result") or {}
        times = [t for t in (num(x) for x in r.get("frame_ms_all", []) or []) if t is not None]
        pred = r.get("prediction") if isinstance(r.get("prediction"), dict) else None
        pred_txt = "" if pred is None else (
            f"{'ok' if pred.get('pass') else 'MISMATCH'} "
            f"({100 * (num(pred.get('fraction_within')) or 0):.2f}% within)")
        cls = rec["status"] if rec["status"] != "ok" else ("front" if rec["index"] in fronts else "")
        status = rec["status"] + (f": {rec['reason']}" if rec["reason"] else "")
        image = (f'<a href="{esc(rec["images"]["out"])}">png</a>' if "out" in rec.get("images", {})
                 else "")
        rows.append(
            f'<tr class="{cls}"><td class="n">{rec["index"]}</td><td>{esc(rec["backend"])}</td>'
            f'<td>{esc(rec["scene"])}</td><td>{esc(rec["settings"])}</td>'
            f'<td class="n">{esc(r.get("samples", ""))}</td>'
            + td_num(r.get("frame_ms"))
            + f'<td class="n">{esc(fmt_num(min(times), 3) + "-" + fmt_num(max(times), 3)) if times else ""}</td>'
            + td_num(dig(r, "metrics", "edge", "rmse")) + td_num(dig(r, "metrics", "edge", "max_abs"))
            + td_num(dig(r, "metrics", "edge", "psnr")) + td_num(dig(r, "metrics", "all", "rmse"))
            + td_num(dig(r, "metrics", "all", "psnr"))
            + f"<td>{esc(pred_txt)}</td><td>{esc(status)}</td><td>{image}</td></tr>")
    rows.append("</table>")
    return "\n".join(rows)


def fastest_at_levels(recs, thresholds):
    """For each threshold the fastest ok run whose edge RMSE is at most it (or None)."""
    out = []
    for t in thresholds:
        best = None
        for r in recs:
            p = point(r) if judged_exactly(r) else None
            if p and p[1] <= t and (best is None or (p[0], r["index"]) < (point(best)[0], best["index"])):
                best = r
        out.append((t, best))
    return out


def html_levels(records, thresholds):
    groups = plot_groups(records)
    if not groups:
        return "<p>No successful runs.</p>"
    parts = []
    for (scene, backend), recs in groups.items():
        parts.append(f"<h3>{esc(scene)} on {esc(backend)}</h3>")
        parts.append("<table><tr><th>edge RMSE &le;</th><th>fastest run</th><th>settings</th>"
                     "<th>frame ms</th><th>edge RMSE</th></tr>")
        for t, r in fastest_at_levels(recs, thresholds):
            if r is None:
                parts.append(f'<tr><td class="n">{t:g}</td><td colspan="4">no run reaches it</td></tr>')
            else:
                parts.append(f'<tr><td class="n">{t:g}</td><td>{esc(r["sample"])} (#{r["index"]})</td>'
                             f'<td>{esc(r["settings"])}</td>' + td_num(r["result"].get("frame_ms"))
                             + td_num(point(r)[1]) + "</tr>")
        parts.append("</table>")
    return "\n".join(parts)


def html_plots(plots):
    if not plots:
        return "<p>No plots (no successful runs).</p>"
    parts = ['<div class="plots">']
    for (scene, backend), (status, value) in plots.items():
        if status == "ok":
            parts.append(f'<figure><img class="plot" src="{esc(value)}" alt="{esc(scene)} on {esc(backend)}">'
                         f"<figcaption>{esc(scene)} on {esc(backend)}</figcaption></figure>")
        else:
            parts.append(f"<p>Plot for {esc(scene)} on {esc(backend)} not drawn: {esc(value)}</p>")
    parts.append("</div>")
    return "\n".join(parts)


def html_perf(report_dir, perf):
    if not perf:
        return "<p>perf_targets was not run.</p>"
    parts = []
    for entry in perf:
        b = entry["backend"]
        if entry["status"] != "ok":
            parts.append(f"<p>{esc(b)}: {esc(entry['status'])}: {esc(entry['reason'])}</p>")
            continue
        try:
            j = json.loads((report_dir / entry["file"]).read_text(encoding="utf-8"))
        except (OSError, ValueError) as e:
            parts.append(f"<p>{esc(b)}: cannot read {esc(entry['file'])}: {esc(e)}</p>")
            continue
        conf = ", ".join(f"{k} {j[k]}" for k in ("renderer", "scene", "width", "height", "triangles",
                                                 "passes") if k in j)
        parts.append(f'<h3>{esc(b)}</h3><p>{esc(conf)} (<a href="{esc(entry["file"])}">json</a>)</p>')
        parts.append("<table><tr><th>target</th><th>measured</th><th>goal</th><th>result</th>"
                     "<th>detail</th></tr>")
        for t in j.get("targets", []):
            ok = t.get("pass")
            verdict = ('<span class="pass">pass</span>' if ok else
                       '<span class="fail">fail</span>' if ok is False else esc(t.get("status", "n/a")))
            goal = f"{t.get('compare', '')} {fmt_num(t.get('target'), 4)} {t.get('unit', '')}".strip()
            parts.append(f"<tr><td>{esc(t.get('name', t.get('id', '')))}</td>"
                         f"{td_num(t.get('measured'))}<td>{esc(goal)}</td><td>{verdict}</td>"
                         f"<td>{esc(t.get('detail', ''))}</td></tr>")
        parts.append("</table>")
    return "\n".join(parts)


def _json_cell(value, report_dir):
    """One value of a hard case: an image path that exists is shown, anything else as text."""
    if isinstance(value, str) and value.lower().endswith((".png", ".jpg", ".jpeg", ".gif", ".webp")):
        if not os.path.isabs(value) and (report_dir / value).is_file():
            return f'<a href="{esc(value)}">{img_tag(value, value, scale=1)}</a>'
        return esc(value) + " (missing)"
    if isinstance(value, float):
        return esc(fmt_num(value, 5))
    if isinstance(value, (dict, list)):
        return f"<code>{esc(json.dumps(value, sort_keys=True))}</code>"
    return esc(value)


def html_hard_cases(report_dir):
    path = report_dir / "hard_cases.json"
    if not path.is_file():
        return None
    try:
        j = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        return f"<p>hard_cases.json cannot be read: {esc(e)}</p>"
    intro = ""
    cases = j
    if isinstance(j, dict):
        intro = j.get("description", "") or j.get("title", "")
        cases = j.get("cases", [j])
    if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
        return f"<pre>{esc(json.dumps(j, indent=2, sort_keys=True))}</pre>"
    keys = []
    for c in cases:
        keys += [k for k in c if k not in keys]
    rows = [f"<p>{esc(intro)}</p>" if intro else "", "<table><tr>"
            + "".join(f"<th>{esc(k)}</th>" for k in keys) + "</tr>"]
    for c in cases:
        rows.append("<tr>" + "".join(f"<td>{_json_cell(c.get(k), report_dir)}</td>" for k in keys) + "</tr>")
    rows.append("</table>")
    return "\n".join(rows)


# ------------------------------------------------------------------------------------------------
# Studies: tools/pattern_study (sample patterns, the book's three rules, section 10.2) and
# tools/flicker_study (the moving quarter-pixel fragment of Figure 10.2, section 10.3). Both
# write their CSV/JSON into the report folder; the page reads them back from there, so
# --html-only redraws the sections from the same files.

# Full runs: pattern_study without --optimize takes about 6 s, flicker_study about 1 s (measured
# on the 2-core build machine). --quick shrinks both to well under a second each; the sections
# are still drawn, so the page test sees their tables and plot.
STUDIES = {
    "pattern_study": {"full": [], "quick": ["--max-count", "16", "--seeds", "2",
                                            "--rule-iterations", "100"],
                      "files": ["pattern_study.csv", "pattern_study.json", "rules.csv"]},
    "flicker_study": {"full": [], "quick": ["--pixels", "1", "--rows", "4"],
                      "files": ["flicker_study.csv", "flicker_study.json", "flicker_frames.csv"]},
}
PATTERN_FAMILY_ORDER = ["book", "optimized", "jitterh", "d3d", "grid", "jittered", "rooks",
                        "halton", "r2"]
FLICKER_METHOD_ORDER = ["aliased", "box", "tent", "gaussian"]


def run_studies(bin_dir, report_dir, quick, timeout):
    """Runs each study tool into report_dir; returns [{name, status, reason, wall_s, args}]."""
    out = []
    for name, spec in STUDIES.items():
        args = spec["quick" if quick else "full"]
        r = run_tool([str(Path(bin_dir) / name), "--out", str(report_dir), *args],
                     [report_dir / f for f in spec["files"]], timeout)
        entry = {"name": name, "status": r["status"], "reason": r["reason"],
                 "wall_s": r["wall_s"], "args": args}
        tool_progress(f"[study] {name}", entry)
        out.append(entry)
    return out


def read_csv_rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def study_status_html(meta, name):
    """None when the study ran; otherwise a paragraph saying why its section is empty."""
    entry = next((s for s in meta.get("studies", []) if s.get("name") == name), None)
    if entry is None:
        return f"<p>{esc(name)} was not run for this report.</p>"
    if entry.get("status") != "ok":
        return f"<p>{esc(name)}: {esc(entry.get('status'))}: {esc(entry.get('reason'))}</p>"
    return None


def _pattern_metric_table(rows, metric, label):
    """One table: a row per sample count of the book's table, a column per family."""
    by = {(r["family"], int(r["count"])): r for r in rows}
    counts = sorted({int(r["count"]) for r in rows if r["family"] == "book"})
    families = [f for f in PATTERN_FAMILY_ORDER if any((f, n) in by for n in counts)]
    families += sorted({r["family"] for r in rows} - set(families))
    head = "".join(f"<th>{esc(f)}</th>" for f in families)
    out = [f"<h4>{esc(label)}</h4>", f"<table><tr><th>N</th>{head}</tr>"]
    for n in counts:
        vals = {f: num(float(by[(f, n)][metric])) if (f, n) in by and by[(f, n)][metric] else None
                for f in families}
        best = min((v for v in vals.values() if v is not None), default=None)
        cells = []
        for f in families:
            v = vals[f]
            if v is None:
                cells.append('<td class="n">&ndash;</td>')
                continue
            text = esc(fmt_num(v, 4))
            if best is not None and v <= best * (1 + 1e-9):
                text = f"<b>{text}</b>"
            style = ' style="background:#eef"' if f == "book" else ""
            cells.append(f'<td class="n"{style}>{text}</td>')
        out.append(f'<tr><td class="n">{n}</td>' + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def html_pattern_study(report_dir, meta):
    status = study_status_html(meta, "pattern_study")
    if status:
        return status
    try:
        rows = read_csv_rows(report_dir / "pattern_study.csv")
        rules = read_csv_rows(report_dir / "rules.csv")
        edges = json.loads((report_dir / "pattern_study.json").read_text(encoding="utf-8"))["edges"]
    except (OSError, ValueError, KeyError) as e:
        return f"<p>pattern_study output cannot be read: {esc(e)}</p>"
    parts = [
        "<p>Every pattern family at every sample count N of the book's Table 10.1, judged by "
        "the edge-coverage error: for straight edges at "
        f"{esc(edges.get('angles'))} directions and {esc(edges.get('offsets'))} offsets "
        "across a pixel, the exact area of the pixel on the inside of the edge against the "
        "fraction of the N samples that land inside (box weights). <b>rms</b> is the root mean "
        "square of that difference over all the edges, <b>max</b> the worst edge, "
        "<b>near-vertical</b> the rms over edges within 10 degrees of vertical, the case of "
        "the book's moving-rectangle argument. Lower is better; the best value of each row is "
        "bold, the book's column shaded. Seeded families (jittered, rooks) show seed 1. "
        "<code>optimized</code> is the suite's own annealed N-rooks set. Data: "
        '<a href="pattern_study.csv">pattern_study.csv</a>, '
        '<a href="pattern_study.json">pattern_study.json</a>.</p>',
        _pattern_metric_table(rows, "rms_edge_error", "rms edge error"),
        _pattern_metric_table(rows, "max_edge_error", "max edge error"),
        _pattern_metric_table(rows, "rms_near_vertical", "rms edge error, near-vertical edges"),
        "<h3>The book's three rules, measured</h3>",
        "<p>Section 10.2 gives three rules for choosing sample positions. Each row compares a "
        "set without the rule's property (a) with one that has it (b) on the named measure; "
        "the verdict says whether b is better, as the rule predicts. \"best found\" rows are "
        "the lowest error the annealer reached under each constraint, so they measure what the "
        "constraint allows, not one particular set. Data: "
        '<a href="rules.csv">rules.csv</a>.</p>',
        "<table><tr><th>rule</th><th>N</th><th>measure</th><th>a</th><th>value a</th><th>b</th>"
        "<th>value b</th><th>verdict</th><th>what it compares</th></tr>",
    ]
    for r in rules:
        verdict = r.get("verdict", "")
        cls = ("pass" if verdict.startswith("supports") else
               "fail" if verdict.startswith("against") else "")
        parts.append(
            f"<tr><td>{esc(r.get('rule'))}</td><td class=\"n\">{esc(r.get('count'))}</td>"
            f"<td>{esc(r.get('metric'))}</td><td>{esc(r.get('a'))}</td>"
            + td_num(num(float(r["value_a"])) if r.get("value_a") else None)
            + f"<td>{esc(r.get('b'))}</td>"
            + td_num(num(float(r["value_b"])) if r.get("value_b") else None)
            + f'<td><span class="{cls}">{esc(verdict)}</span></td>'
            f"<td>{esc(r.get('explanation'))}</td></tr>")
    parts.append("</table>")
    return "\n".join(parts)


def flicker_plot_row(frames):
    """The vertical offset the plot shows: 1/4 px if it was studied (the fragment then sits
    across the pixel centre's height, so point sampling sees it in some frames), else row 0."""
    offsets = sorted({float(r["y_offset"]) for r in frames})
    return min(offsets, key=lambda y: abs(y - 0.25)) if offsets else None


def write_flicker_plot(report_dir, frames, experiment):
    """Writes flicker_peak.png; returns (rel path, None) or (None, reason)."""
    exe, term = gnuplot_terminal()
    if not exe:
        return None, "gnuplot with a png terminal not found"
    y = flicker_plot_row(frames)
    rel = "flicker_peak.png"
    methods = [m for m in FLICKER_METHOD_ORDER if any(r["method"] == m for r in frames)]
    series = {}
    for m in methods:
        pts = sorted((float(r["x_offset"]), float(r["peak"])) for r in frames
                     if r["method"] == m and float(r["y_offset"]) == y)
        period = [p for x, p in pts if x < 1.0] or [p for _, p in pts]
        mean = sum(period) / len(period) if period else 0.0
        series[m] = (pts, mean)
    lines = [
        f"set terminal {term} size 960,720 noenhanced"
        + (" font ',10'" if term == "pngcairo" else ""),
        "set multiplot layout 2,1 title " + gp_str(
            f"A {fmt_num(experiment.get('fragment_size_px'), 4)} x "
            f"{fmt_num(experiment.get('fragment_size_px'), 4)} px fragment moving in "
            f"{fmt_num(experiment.get('step_px'), 4)} px steps (vertical offset {y:g} px): "
            "the brightest pixel, frame by frame"),
        "set grid", "set key outside right top", "set rmargin 22",
        "set xlabel 'fragment position, pixels from the start'",
    ]
    for i, m in enumerate(methods):
        pts, mean = series[m]
        lines.append(f"$m{i} << EOD")
        lines += [f"{x:.6g} {p:.9g} {p / mean if mean > 0 else 0:.9g}" for x, p in pts]
        lines.append("EOD")
    styles = {"aliased": "lc rgb '#bb0000' pt 7", "box": "lc rgb '#0066cc' pt 5",
              "tent": "lc rgb '#008800' pt 9", "gaussian": "lc rgb '#aa6600' pt 13"}
    lines += ["set ylabel 'value of the brightest pixel'", "set yrange [0:1.05]"]
    lines.append("plot " + ", ".join(f"$m{i} using 1:2 with linespoints {styles.get(m, '')} "
                                     f"title {gp_str(m)}" for i, m in enumerate(methods)))
    lines += ["set ylabel 'brightest pixel / its mean over positions'", "set yrange [0:*]"]
    lines.append("plot " + ", ".join(f"$m{i} using 1:3 with linespoints {styles.get(m, '')} "
                                     f"title {gp_str(m)}" for i, m in enumerate(methods)))
    lines.append("unset multiplot")
    err = run_gnuplot(exe, lines, report_dir / rel)
    return (None, err) if err else (rel, None)


def html_flicker_study(report_dir, meta):
    status = study_status_html(meta, "flicker_study")
    if status:
        return status
    try:
        j = json.loads((report_dir / "flicker_study.json").read_text(encoding="utf-8"))
        rows = read_csv_rows(report_dir / "flicker_study.csv")
        frames = read_csv_rows(report_dir / "flicker_frames.csv")
    except (OSError, ValueError) as e:
        return f"<p>flicker_study output cannot be read: {esc(e)}</p>"
    ex = j.get("experiment", {})
    measures = j.get("measures", {})
    cols = ["peak_mean", "peak_flicker", "max_pixel_step", "max_step_relative", "total_mean",
            "total_flicker", "visible_fraction", "centroid_error_max"]
    parts = [
        f"<p>The book's Figure 10.2: a bright fragment (value {esc(ex.get('brightness'))}) "
        f"{esc(ex.get('fragment_size_px'))} &times; {esc(ex.get('fragment_size_px'))} px, a "
        f"quarter of a pixel, moves horizontally over {esc(ex.get('travel_px'))} px in "
        f"{esc(fmt_num(ex.get('step_px'), 4))} px steps, in {esc(ex.get('rows'))} rows that put it "
        "at as many vertical offsets within a pixel. Each position is rendered by the "
        "reference four ways: <b>aliased</b> (one point sample at the pixel centre), "
        "<b>box</b> (unweighted area sampling, the exact area in each pixel), <b>tent</b> and "
        "<b>gaussian</b> (weighted area sampling, footprints overlapping the neighbours). "
        "In the table the flicker measures (peak_flicker, max_pixel_step, max_step_relative, "
        "total_flicker) are the worst row's, since flicker is what one moving fragment shows "
        "from frame to frame; the means and visible_fraction pool every frame. Per-row values "
        "are in "
        '<a href="flicker_study.csv">flicker_study.csv</a>, every frame in '
        '<a href="flicker_frames.csv">flicker_frames.csv</a>.</p>',
        "<table><tr><th>method</th>" + "".join(f"<th>{esc(c)}</th>" for c in cols) + "</tr>",
    ]
    summary = j.get("summary", {})
    for m in [m for m in FLICKER_METHOD_ORDER if m in summary] + sorted(
            set(summary) - set(FLICKER_METHOD_ORDER)):
        s = summary[m]
        parts.append(f"<tr><td>{esc(m)}</td>" + "".join(td_num(s.get(c)) for c in cols) + "</tr>")
    parts.append("</table><dl>")
    for c in cols:
        if c in measures:
            parts.append(f"<dt><code>{esc(c)}</code></dt><dd>{esc(measures[c])}</dd>")
    parts.append("</dl>")
    rel, err = write_flicker_plot(report_dir, frames, ex)
    if rel:
        parts.append(f'<figure><img class="plot" src="{esc(rel)}" alt="flicker of the brightest '
                     'pixel"><figcaption>Top: the brightest pixel\'s value at each position of '
                     'one row. Bottom: the same divided by its mean over the positions, so the '
                     "four methods' pulsing can be compared.</figcaption></figure>")
    else:
        parts.append(f"<p>Flicker plot not drawn: {esc(err)}</p>")
    by_row = [r for r in rows if r["row"] != "all"]
    if by_row:
        parts.append("<details><summary>per vertical offset</summary><table><tr><th>method</th>"
                     "<th>y offset</th>" + "".join(f"<th>{esc(c)}</th>" for c in cols) + "</tr>")
        for r in by_row:
            parts.append(f"<tr><td>{esc(r['method'])}</td>" + td_num(num(float(r["y_offset"])))
                         + "".join(td_num(num(float(r[c])) if r.get(c) else None) for c in cols)
                         + "</tr>")
        parts.append("</table></details>")
    return "\n".join(parts)


def write_html(report_dir, meta, records, sweeps, plots, perf):
    counts = {s: sum(1 for r in records if r["status"] == s) for s in ("ok", "skipped", "error")}
    fronts = set()
    for recs in plot_groups(records).values():
        fronts |= {r["index"] for r in pareto_front(recs)}
    body = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        "<title>aa-suite: speed against error</title>", f"<style>{CSS}</style></head><body>",
        "<h1>aa-suite: speed against error</h1>",
        f"<p>{esc(meta['mode'])} sweep, backends {esc(', '.join(meta['backends']))}; "
        f"{len(records)} runs: {counts['ok']} ok, {counts['skipped']} skipped, "
        f"{counts['error']} errors; {meta['elapsed_s']:.0f} s. Errors are measured against the "
        "exact area-coverage reference (or the filtered reference for tent/gaussian); "
        "\"edge\" = pixels the reference sees partly covered. Frame time is the median of "
        "the --repeat timed frames. Data: <a href=\"results.csv\">results.csv</a>, "
        "<a href=\"results.json\">results.json</a>.</p>",
    ]
    if counts["error"]:
        body.append("<h2>Errors</h2><ul>")
        for r in records:
            if r["status"] == "error":
                body.append(f"<li>#{r['index']} {esc(r['sample'])} {esc(r['backend'])} "
                            f"{esc(r['scene'])} {esc(r['settings'])}: {esc(r['reason'])}</li>")
        body.append("</ul>")
    body.append("<h2>Fastest technique for each error level</h2>")
    body.append("<p>Among the runs judged against the exact box reference, per scene and "
                "backend: the lowest median frame time whose edge RMSE is at most the level.</p>")
    body.append(html_levels(records, meta["thresholds"]))
    body.append("<h2>Error against frame time</h2>")
    body.append("<p>Log-log; one line per series, its points along the first axis of the "
                "sample's sweep; circles on the dashed staircase are the Pareto front (no other "
                "run is both faster and more accurate; those rows are green in the tables).</p>")
    body.append(html_plots(plots))
    for sw in sweeps:
        recs = [r for r in records if r["sample"] == sw["program"]]
        body.append(f'<h2 id="{esc(sw["program"])}">{esc(sw["title"])}</h2>')
        if sw["description"]:
            body.append(f"<p>{esc(sw['description'])}</p>")
        body.append(html_showcase(sw, records))
        body.append(html_run_table(recs, fronts))
    body.append("<h2>Performance targets (perf_targets)</h2>")
    body.append(html_perf(report_dir, perf))
    body.append('<h2 id="pattern_study">Pattern study: where to put the samples (10.2)</h2>')
    body.append(html_pattern_study(report_dir, meta))
    body.append('<h2 id="flicker_study">Flicker study: a moving quarter-pixel fragment (10.3)</h2>')
    body.append(html_flicker_study(report_dir, meta))
    hard = html_hard_cases(report_dir)
    if hard is not None:
        body.append("<h2>Hard cases</h2>")
        body.append(hard)
    body.append("</body></html>")
    write_atomically(report_dir / "index.html", "\n".join(body) + "\n")


# ------------------------------------------------------------------------------------------------
# main


def render_outputs(report_dir, meta, records, sweeps, perf):
    write_csv(report_dir / "results.csv", records)
    plots = write_plots(report_dir, records, sweeps)
    write_html(report_dir, meta, records, sweeps, plots, perf)


def parse_args(argv):
    ap = argparse.ArgumentParser(description="Run every sample's sweep and write the "
                                 "speed-against-error report to OUT/report/.")
    ap.add_argument("--bin", help="folder with the built programs (build/bin)")
    ap.add_argument("--out", required=True, help="output folder; the report goes to OUT/report")
    ap.add_argument("--quick", action="store_true", help="the small sweep of each sample (tests)")
    ap.add_argument("--backends", default="osmesa,egl", help="comma-separated (default osmesa,egl; "
                    "the programs' default backend is moved first)")
    ap.add_argument("--samples-dir", default=str(DEFAULT_SAMPLES_DIR),
                    help="folder whose */sweep.json declare the runs")
    ap.add_argument("--only", default="", help="comma-separated programs to run (default: all)")
    ap.add_argument("--thresholds", default=",".join(f"{t:g}" for t in DEFAULT_THRESHOLDS),
                    help="edge-RMSE levels of the fastest-technique table (comma-separated)")
    ap.add_argument("--timeout", type=int, default=180, help="seconds per run")
    ap.add_argument("--no-perf", action="store_true", help="do not run perf_targets")
    ap.add_argument("--no-studies", action="store_true",
                    help="do not run pattern_study and flicker_study")
    ap.add_argument("--html-only", action="store_true",
                    help="rewrite results.csv, plots and index.html from OUT/report/results.json "
                    "(e.g. after hard_cases.json appeared) without running anything")
    ap.add_argument("--plan", action="store_true", help="print the planned runs as JSON and exit")
    a = ap.parse_args(argv)
    a.backends = [b for b in a.backends.split(",") if b]
    try:
        a.thresholds = sorted({float(t) for t in a.thresholds.split(",") if t}, reverse=True)
    except ValueError:
        ap.error(f"--thresholds: expected numbers, got {a.thresholds!r}")
    if not a.backends:
        ap.error("--backends: expected at least one backend")
    if not a.html_only and not a.plan and not a.bin:
        ap.error("--bin is required")
    return a


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    report_dir = Path(a.out).resolve() / "report"
    if a.html_only:
        try:
            saved = json.loads((report_dir / "results.json").read_text(encoding="utf-8"))
        except (OSError, ValueError) as e:
            print(f"report.py: {report_dir / 'results.json'}: {e}", file=sys.stderr)
            return 2
        render_outputs(report_dir, saved["meta"], saved["runs"], saved["sweeps"], saved["perf"])
        print(f"report: {report_dir / 'index.html'}")
        return 0
    try:
        sweeps = load_sweeps(a.samples_dir, a.quick)
    except BadSweep as e:
        print(f"report.py: {e}", file=sys.stderr)
        return 2
    if a.only:
        wanted = a.only.split(",")
        sweeps = [s for s in sweeps if s["program"] in wanted]
    if not sweeps:
        print(f"report.py: no sweep.json under {a.samples_dir}", file=sys.stderr)
        return 2
    if a.plan:
        print(json.dumps(plan_runs(sweeps, a.backends), indent=1))
        return 0
    bin_dir = Path(a.bin).resolve()
    if not bin_dir.is_dir():
        print(f"report.py: --bin {a.bin}: not a folder", file=sys.stderr)
        return 2

    t_start = time.monotonic()
    backends = default_backend_first(a.backends, sweeps, bin_dir)
    runs = plan_runs(sweeps, backends)
    (report_dir / "img").mkdir(parents=True, exist_ok=True)
    by_name = {s["program"]: s for s in sweeps}
    print(f"report: {len(runs)} runs ({'quick' if a.quick else 'full'} sweep) on "
          f"{', '.join(backends)} -> {report_dir}", flush=True)
    records = []
    global SERVERS
    SERVERS = aa_serve.Servers(bin_dir) if aa_serve.enabled() else None
    try:
        for run in runs:
            rec = execute(run, by_name[run["sample"]], bin_dir, report_dir, a.timeout)
            print(progress_line(rec, len(runs)), flush=True)
            records.append(rec)
    finally:
        if SERVERS is not None:
            SERVERS.close()
        SERVERS = None
    perf = [] if a.no_perf else run_perf_targets(bin_dir, report_dir, backends, a.quick, 600)
    studies = [] if a.no_studies else run_studies(bin_dir, report_dir, a.quick, 300)

    meta = {"mode": "quick" if a.quick else "full", "backends": backends, "studies": studies,
            "thresholds": a.thresholds, "elapsed_s": round(time.monotonic() - t_start, 1),
            "generated": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}
    write_atomically(report_dir / "results.json", json.dumps(
        {"meta": meta, "sweeps": sweeps, "runs": records, "perf": perf}, indent=1) + "\n")
    render_outputs(report_dir, meta, records, sweeps, perf)

    counts = {s: sum(1 for r in records if r["status"] == s) for s in ("ok", "skipped", "error")}
    perf_errors = sum(1 for p in perf if p["status"] == "error")
    study_errors = sum(1 for s in studies if s["status"] == "error")
    print(f"report: {counts['ok']} ok, {counts['skipped']} skipped, {counts['error']} errors"
          + (f", perf_targets errors: {perf_errors}" if perf_errors else "")
          + (f", study errors: {study_errors}" if study_errors else "")
          + f" in {time.monotonic() - t_start:.0f} s -> {report_dir / 'index.html'}", flush=True)
    return 1 if counts["error"] or perf_errors or study_errors else 0


if __name__ == "__main__":
    sys.exit(main())
