#!/usr/bin/env python3
"""aa-suite's speed-against-error report.

    python3 scripts/report.py --bin build/bin --out out [--quick] [--backends osmesa,egl]
                              [--drivers auto | llvmpipe,softpipe | llvmpipe,softpipe:egl@quick]

Every sample declares the runs it wants in samples/<name>/sweep.json (format below); this script
runs each of them on every backend and Mesa driver (GALLIUM_DRIVER, --drivers; by default
the driver the programs get, llvmpipe, on every backend plus softpipe's quick sweep on egl only
when a probe run gets softpipe), collects the one-line --json results, and writes OUT/report/: results.csv
(a row per run, with its driver), results.json, plots (gnuplot: per scene, driver and backend,
and per scene the drivers' and backends' Pareto fronts together; plots.json lists each plot's
series), img/ and index.html. perf_targets and the studies run on the first (default) driver
only. It also runs the
two studies into OUT/report/ (tools/pattern_study: pattern_study.csv/json, rules.csv;
tools/flicker_study: flicker_study.csv/json, flicker_frames.csv, plotted as flicker_peak.png;
tiny versions with --quick, none with --no-studies) and gives each a section of the page.
scripts/ref_bench.py (the exact reference's time against cairo's on the same triangles; the 1k
scene once with --quick, none with --no-bench) writes OUT/report/ref_bench.json, shown as a table.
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
                                          # entry is dropped (a list = any of; "scene",
                                          # "backend" and "driver" may be keys too)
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

This file is the entry point; each job is a module beside it:
  report_sweeps.py   reading sweep.json files and planning the runs
  report_running.py  running the samples (through aa_worker: --batch workers) and the tools
  report_csv.py      results.csv
  report_plots.py    the gnuplot plots of speed against error
  report_html.py     index.html: its sections built from the records, and their order
  report_studies.py  pattern_study and flicker_study and their sections
  report_common.py   constants and small helpers the others share
"""

import argparse
import datetime
import json
import os
import sys
import time
from pathlib import Path


from report_common import BadSweep, DEFAULT_SAMPLES_DIR, DEFAULT_THRESHOLDS, write_atomically
from report_sweeps import load_sweeps, plan_runs
from report_running import (default_backend_first, execute, parse_drivers, progress_line,
                            resolve_drivers, run_perf_targets)
from report_csv import write_csv
from report_plots import write_plots
from report_html import html_page
from report_bench import run_ref_bench
from report_studies import run_studies


def write_html(report_dir, meta, records, sweeps, plots, perf):
    write_atomically(report_dir / "index.html",
                     html_page(report_dir, meta, records, sweeps, plots, perf))


# ------------------------------------------------------------------------------------------------
# main


def render_outputs(report_dir, meta, records, sweeps, perf):
    write_csv(report_dir / "results.csv", records)
    plots = write_plots(report_dir, records, sweeps)
    # What each plot holds (its series' labels): for scripts and the page test.
    write_atomically(report_dir / "plots.json", json.dumps(plots, indent=1) + "\n")
    write_html(report_dir, meta, records, sweeps, plots, perf)


def parse_args(argv):
    ap = argparse.ArgumentParser(description="Run every sample's sweep and write the "
                                 "speed-against-error report to OUT/report/.")
    ap.add_argument("--bin", help="folder with the built programs (build/bin)")
    ap.add_argument("--out", required=True, help="output folder; the report goes to OUT/report")
    ap.add_argument("--quick", action="store_true", help="the small sweep of each sample (tests)")
    ap.add_argument("--backends", default="osmesa,egl", help="comma-separated (default osmesa,egl; "
                    "the programs' default backend is moved first)")
    ap.add_argument("--drivers", default="auto",
                    help="comma-separated Mesa drivers (GALLIUM_DRIVER), each NAME or "
                    "NAME:BACKEND[+BACKEND] for some backends only, optionally ending in @quick "
                    "(that driver gets the quick sweep) or @full; every run is done per driver. "
                    "auto (default): the driver the programs get (llvmpipe) on every backend, "
                    "plus softpipe:egl@quick if a probe run gets the softpipe renderer")
    ap.add_argument("--samples-dir", default=str(DEFAULT_SAMPLES_DIR),
                    help="folder whose */sweep.json declare the runs")
    ap.add_argument("--only", default="", help="comma-separated programs to run (default: all)")
    ap.add_argument("--thresholds", default=",".join(f"{t:g}" for t in DEFAULT_THRESHOLDS),
                    help="edge-RMSE levels of the fastest-technique table (comma-separated)")
    ap.add_argument("--timeout", type=int, default=180, help="seconds per run")
    ap.add_argument("--no-perf", action="store_true", help="do not run perf_targets")
    ap.add_argument("--no-bench", action="store_true",
                    help="do not run scripts/ref_bench.py (the exact reference against cairo)")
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
    if a.drivers != "auto":
        try:
            parse_drivers(a.drivers, a.backends)
        except ValueError as e:
            ap.error(str(e))
    if not a.html_only and not a.plan and not a.bin:
        ap.error("--bin is required")
    return a


def selected_sweeps(a, quick):
    sweeps = load_sweeps(a.samples_dir, quick)
    if a.only:
        wanted = a.only.split(",")
        sweeps = [s for s in sweeps if s["program"] in wanted]
    return sweeps


def other_sweeps(a, drivers):
    """{mode: sweeps} for the drivers that asked for another sweep than the report's mode."""
    mode = "quick" if a.quick else "full"
    wanted = {d.get("sweep") for d in drivers} - {None, mode}
    return {m: selected_sweeps(a, m == "quick") for m in wanted}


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
        sweeps = selected_sweeps(a, a.quick)
        # The other mode's sweeps must read too: a driver@quick (auto's softpipe) uses them.
        load_sweeps(a.samples_dir, not a.quick)
    except BadSweep as e:
        print(f"report.py: {e}", file=sys.stderr)
        return 2
    if not sweeps:
        print(f"report.py: no sweep.json under {a.samples_dir}", file=sys.stderr)
        return 2
    bin_dir = Path(a.bin).resolve() if a.bin else None
    if bin_dir is not None and not bin_dir.is_dir():
        print(f"report.py: --bin {a.bin}: not a folder", file=sys.stderr)
        return 2
    if a.plan:  # "auto" needs the programs to probe softpipe; without --bin: the first driver
        if bin_dir is not None:
            backends = default_backend_first(a.backends, sweeps, bin_dir)
            drivers = resolve_drivers(a.drivers, backends, sweeps, bin_dir, a.quick)
        else:
            backends = a.backends
            drivers = ([{"name": n, "backends": bs, "env": {"GALLIUM_DRIVER": n}, "sweep": sw}
                        for n, bs, sw in parse_drivers(a.drivers, backends)] if a.drivers != "auto"
                       else [{"name": os.environ.get("GALLIUM_DRIVER") or "default",
                              "backends": backends, "env": {}}])
        print(json.dumps(plan_runs(sweeps, backends, drivers, other_sweeps(a, drivers)), indent=1))
        return 0

    t_start = time.monotonic()
    backends = default_backend_first(a.backends, sweeps, bin_dir)
    drivers = resolve_drivers(a.drivers, backends, sweeps, bin_dir, a.quick)
    runs = plan_runs(sweeps, backends, drivers, other_sweeps(a, drivers))
    (report_dir / "img").mkdir(parents=True, exist_ok=True)
    by_name = {s["program"]: s for s in sweeps}
    print(f"report: {len(runs)} runs ({'quick' if a.quick else 'full'} sweep) on "
          + "; ".join(f"{d['name']} ({d['renderer'] or 'probe failed'}): {', '.join(d['backends'])}"
                      + (f", {d['sweep']} sweep" if d.get("sweep") else "") for d in drivers)
          + f" -> {report_dir}", flush=True)
    records = []
    for run in runs:
        rec = execute(run, by_name[run["sample"]], bin_dir, report_dir, a.timeout)
        print(progress_line(rec, len(runs)), flush=True)
        records.append(rec)
    # perf_targets and the studies on the default (first) driver only: perf_targets' goals are
    # budgets for the driver a user gets, and the studies do not depend on the driver much.
    default_driver, default_env = drivers[0]["name"], drivers[0]["env"]
    perf = [] if a.no_perf else run_perf_targets(bin_dir, report_dir, backends, a.quick, 600,
                                                 default_driver, default_env)
    studies = [] if a.no_studies else run_studies(bin_dir, report_dir, a.quick, 300,
                                                  default_driver, default_env)
    bench = None if a.no_bench else run_ref_bench(bin_dir, report_dir, a.quick, 600)

    meta = {"mode": "quick" if a.quick else "full", "backends": backends, "drivers": drivers,
            "default_driver": default_driver, "studies": studies, "ref_bench": bench,
            "thresholds": a.thresholds, "elapsed_s": round(time.monotonic() - t_start, 1),
            "generated": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}
    write_atomically(report_dir / "results.json", json.dumps(
        {"meta": meta, "sweeps": sweeps, "runs": records, "perf": perf}, indent=1) + "\n")
    render_outputs(report_dir, meta, records, sweeps, perf)

    counts = {s: sum(1 for r in records if r["status"] == s) for s in ("ok", "skipped", "error")}
    perf_errors = sum(1 for p in perf if p["status"] == "error")
    study_errors = sum(1 for s in studies if s["status"] == "error")
    study_errors += bool(bench and bench["status"] == "error")
    print(f"report: {counts['ok']} ok, {counts['skipped']} skipped, {counts['error']} errors"
          + (f", perf_targets errors: {perf_errors}" if perf_errors else "")
          + (f", study errors: {study_errors}" if study_errors else "")
          + f" in {time.monotonic() - t_start:.0f} s -> {report_dir / 'index.html'}", flush=True)
    return 1 if counts["error"] or perf_errors or study_errors else 0


if __name__ == "__main__":
    sys.exit(main())
