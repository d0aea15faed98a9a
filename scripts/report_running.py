"""Running the planned sweep and the tools, one result record per run."""

import json
import os
import resource
import subprocess
import time
from pathlib import Path

import aa_worker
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


def run_env(run):
    """The variables a planned run sets (report_sweeps.plan_runs copies its driver's)."""
    env = run.get("env")
    return dict(env) if isinstance(env, dict) else driver_env(run.get("driver"))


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
        # Through the sample's --batch worker (aa_worker.py; AA_WORKER=0: a process). Mesa reads
        # GALLIUM_DRIVER once per process, so each driver's runs have workers of their own.
        p = aa_worker.run(cmd, timeout=timeout, env_add=run_env(run))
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
    mismatch = renderer_mismatch(run["driver"], result.get("renderer"), run_env(run))
    if mismatch:  # a row labelled softpipe that llvmpipe drew would be a wrong answer, not a skip
        rec["status"] = "error"
        rec["reason"] = mismatch
        return rec
    rec["images"] = {k: rel for k, rel in images.items() if (report_dir / rel).is_file()}
    missing = sorted(set(images) - set(rec["images"]))
    if missing:
        rec["status"] = "error"
        rec["reason"] = "image not written: " + ", ".join(IMAGE_FLAGS[k] for k in missing)
    return rec


def progress_line(rec, total):
    width = len(str(total))
    head = (f"[{rec['index']:>{width}}/{total}] {rec['sample']} {rec['driver']} {rec['backend']} "
            f"{rec['scene']} {rec['settings']}")
    if rec["status"] == "ok":
        r = rec["result"]
        return (f"{head}: {fmt_num(r.get('frame_ms'), 4)} ms, edge rmse "
                f"{fmt_num(dig(r, 'metrics', 'edge', 'rmse'), 4)}  ({rec['wall_s']:.1f} s, "
                f"cpu {rec.get('cpu_s', 0):.1f} s)")
    word = "SKIP" if rec["status"] == "skipped" else "ERROR"
    return f"{head}: {word} ({rec['reason']})"


# ------------------------------------------------------------------------------------------------
# Drivers: Mesa picks its Gallium driver from GALLIUM_DRIVER (llvmpipe, softpipe, ...), read when
# a program makes its context; every planned run is done once per driver of --drivers.


def driver_env(driver):
    """The variables a run asked for `driver` gets."""
    return {} if driver in (None, "", "default") else {"GALLIUM_DRIVER": driver}


def renderer_mismatch(driver, renderer, env=None):
    """A reason when a run that set GALLIUM_DRIVER=`driver` (env) reports another renderer, else
    None. Mesa names its renderers after the driver ("softpipe", "llvmpipe (LLVM 15.0.6, 256
    bits)"); a driver that Mesa does not have falls back to another one silently (or fails to
    make a context). A run that set nothing got the caller's driver, whatever it is."""
    env = driver_env(driver) if env is None else env
    if env.get("GALLIUM_DRIVER") != driver or not isinstance(renderer, str) or not renderer:
        return None
    if driver.lower() in renderer.lower():
        return None
    return f"asked for GALLIUM_DRIVER={driver} but the renderer is {renderer!r}"


def probe_renderer(bin_dir, sweeps, env, backend):
    """The renderer a run with the variables `env` on `backend` gets: `--caps --json` of the
    first built sample (a 16 x 16 probe context, about 1 s), through the same workers as the
    runs. None when it cannot run."""
    for sw in sweeps:
        prog = Path(bin_dir) / sw["program"]
        if not prog.is_file():
            continue
        try:
            p = aa_worker.run([str(prog), "--backend", backend, "--caps", "--json"], timeout=60,
                             env_add=env)
        except (OSError, subprocess.TimeoutExpired):
            return None
        j = parse_result_line(p.stdout) if p.returncode == 0 else None
        renderer = j.get("renderer") if isinstance(j, dict) else None
        return renderer if isinstance(renderer, str) and renderer else None
    return None


def resolve_drivers(spec, backends, sweeps, bin_dir, quick=False):
    """--drivers as [{"name", "backends", "env", "renderer"}] in run order, the first the
    default driver (perf_targets and the studies run on it). env: the variables its runs set.

    spec: "auto", or comma-separated entries NAME or NAME:BACKEND[+BACKEND...] (that driver on
    those backends only; its runs set GALLIUM_DRIVER=NAME), each optionally ending in @quick or
    @full: that driver's runs are the quick (or full) sweep whatever the report's mode ("sweep"
    in the dict; None: the report's). "auto": first the driver the
    programs get now, on every backend, with nothing set (named after GALLIUM_DRIVER of the
    environment, else the probed renderer's first word: "llvmpipe"; on a machine whose EGL
    device is a GPU, that GPU's driver, which GALLIUM_DRIVER would not change), then softpipe
    on egl only, with the quick sweep, when a probe run with GALLIUM_DRIVER=softpipe reports the
    softpipe renderer. Softpipe costs about 3 times llvmpipe per run (single-threaded; its
    skips, 2/3 of its runs, cost a context each), and its errors do not depend on the
    window-system backend (the same rasterizer draws into an FBO). Measured on the shared
    2-core machine (full report, sweeps only): llvmpipe alone 91 s at load 1-3 (122 s at load
    3-5); softpipe's runs added 20 s with its quick sweep on egl (this default; 28 runs, 29 s at
    load 3-5) and 131 s with its full sweep there (--drivers llvmpipe,softpipe:egl; 163 runs,
    205 s at load 3-5). The whole quick report: 30 s without softpipe, 62 s with."""
    probed = {}

    def renderer(env, backend):
        key = (tuple(sorted(env.items())), backend)
        if key not in probed:
            probed[key] = probe_renderer(bin_dir, sweeps, env, backend)
        return probed[key]

    if spec == "auto":
        r = renderer({}, backends[0])
        first = os.environ.get("GALLIUM_DRIVER") or (r.split()[0] if r else "default")
        entries = [(first, list(backends), {}, None)]
        soft_backends = [b for b in backends if b == "egl"] or backends[:1]
        if first != "softpipe":
            r = renderer(driver_env("softpipe"), soft_backends[0])
            if r and renderer_mismatch("softpipe", r) is None:
                # The quick sweep unless the report is quick anyway (then None: the same).
                entries.append(("softpipe", soft_backends, driver_env("softpipe"),
                                None if quick else "quick"))
    else:
        entries = [(n, bs, driver_env(n), sweep) for n, bs, sweep in parse_drivers(spec, backends)]
    return [{"name": name, "backends": bs, "env": env, "sweep": sweep,
             "renderer": renderer(env, bs[0])} for name, bs, env, sweep in entries]


def parse_drivers(spec, backends):
    """[(name, backends, sweep)] of an explicit --drivers (sweep: "quick", "full" or None);
    raises ValueError naming the bad entry."""
    entries = []
    for item in (x.strip() for x in spec.split(",")):
        if not item:
            continue
        head, at, sweep = item.partition("@")
        if at and sweep not in ("quick", "full"):
            raise ValueError(f"--drivers: {item!r}: expected @quick or @full after the driver")
        name, _, only = head.partition(":")
        bs = [b for b in only.split("+") if b] if only else list(backends)
        bad = [b for b in bs if b not in backends]
        if not name or bad or not bs:
            raise ValueError(f"--drivers: {item!r}: expected NAME or NAME:BACKEND[+BACKEND] with "
                             f"backends among --backends ({', '.join(backends)})")
        if name in [n for n, _, _ in entries]:
            raise ValueError(f"--drivers: {name!r} named twice")
        entries.append((name, [b for b in backends if b in bs], sweep or None))
    if not entries:
        raise ValueError("--drivers: expected at least one driver")
    return entries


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


def run_tool(cmd, outputs, timeout, env_add=None):
    """Runs one tool program (perf_targets, a study); returns {status, reason, wall_s}.
    "ok": exit 0 and every path in `outputs` exists; "skipped": exit 77, reason the last
    stderr line without its "SKIP: "; "error": anything else, with the reason."""
    if not Path(cmd[0]).is_file():
        return {"status": "error", "reason": f"program not built: {cmd[0]}", "wall_s": 0.0}
    t0 = time.monotonic()
    try:
        p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True,
                           timeout=timeout, stdin=subprocess.DEVNULL,
                           env=dict(os.environ, **(env_add or {})))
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


def run_perf_targets(bin_dir, report_dir, backends, quick, timeout, driver=None, env=None):
    """Runs tools/perf_targets per backend on one driver (the default one: its targets are
    budgets for the driver a user gets); returns [{backend, driver, status, reason, file,
    wall_s}]."""
    prog = Path(bin_dir) / "perf_targets"
    out = []
    if not prog.is_file():
        return [{"backend": b, "driver": driver, "status": "error",
                 "reason": f"program not built: {prog}", "file": None} for b in backends]
    for b in backends:
        rel = f"perf_{b}.json"
        cmd = [str(prog), "--backend", b, "--json", str(report_dir / rel)]
        if quick:  # small enough for the one-minute budget; ratios still mean the same thing
            cmd += ["--size", "256", "--triangles", "250", "--passes", "8", "--memory-passes", "64"]
        r = run_tool(cmd, [report_dir / rel], timeout, env)
        entry = {"backend": b, "driver": driver, "status": r["status"], "reason": r["reason"],
                 "file": rel if r["status"] == "ok" else None, "wall_s": r["wall_s"]}
        tool_progress(f"[perf] perf_targets {b}", entry)
        out.append(entry)
    return out
