"""Plots of speed against error, drawn with gnuplot."""

import math
import os
import shutil
import subprocess

from report_common import PLOT_ERROR_FLOOR, dig, fmt_value, num, safe_name
from report_running import last_line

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
