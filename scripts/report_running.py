"""Running the planned sweep and the tools, one result record per run."""

import json
import os
import resource
import subprocess
import time
from pathlib import Path

import aa_serve
from report_common import IMAGE_FLAGS, dig, fmt_num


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
        # A fresh child of the sample's server per run (aa_serve.py; AA_SERVE=0: a process).
        p = aa_serve.run(cmd, timeout=timeout)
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
