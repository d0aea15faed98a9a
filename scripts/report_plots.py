"""Plots of speed against error, drawn with gnuplot."""

import math
import os
import shutil
import subprocess

from report_common import PLOT_ERROR_FLOOR, dig, driver_of, fmt_value, num, safe_name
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


def reference_of(rec):
    return (rec.get("result") or {}).get("reference", "exact-box")


def scene_references(records):
    """{scene: the reference its fronts and tables compare against}: the one most of the
    scene's plottable runs are judged against (a tie goes to "exact-box", then to the name
    first in sort order, so the choice does not depend on run order). A motion scene's runs
    are judged against the shutter-integrated reference (exact-shutter-box): comparing them
    with the box one, which no run uses, would leave its table empty rather than failed. Runs
    judged against another reference (a wider filter: tent, gaussian; a composited line
    reference) have a different target image, so they are plotted but take no part in the
    Pareto front or the per-level table."""
    kinds = scene_reference_counts(records)
    return {sc: min(k, key=lambda kind: (-k[kind], kind != "exact-box", kind))
            for sc, k in kinds.items()}


def scene_reference_counts(records):
    """{scene: {reference: number of plottable runs judged against it}}."""
    kinds = {}
    for rec in records:
        if point(rec):
            k = kinds.setdefault(rec["scene"], {})
            k[reference_of(rec)] = k.get(reference_of(rec), 0) + 1
    return kinds


def pareto_front(recs, reference="exact-box"):
    """The runs no other run beats in both frame time and edge RMSE, fastest first (runs
    judged against `reference` only)."""
    pts = sorted(((point(r) + (r["index"],)), r) for r in recs
                 if point(r) and reference_of(r) == reference)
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
    """{(scene, driver, backend): its plottable runs}, in first-run order. Each group has its
    own Pareto front and fastest-technique table: a user picks a driver, then a technique."""
    groups = {}
    for rec in records:
        if point(rec):
            groups.setdefault((rec["scene"], driver_of(rec), rec["backend"]), []).append(rec)
    return groups


def front_indices(records):
    """The indices of the runs on their (scene, driver, backend) group's Pareto front."""
    refs = scene_references(records)
    return {r["index"] for (scene, _, _), recs in plot_groups(records).items()
            for r in pareto_front(recs, refs[scene])}


def group_label(driver, backend, recs=()):
    """"softpipe on egl", and " (quick sweep)" where the group's runs are another sweep than
    the report's (--drivers softpipe:egl@quick): its front was found among fewer settings."""
    sweep = next((r.get("sweep") for r in recs if r.get("sweep")), None)
    return f"{driver} on {backend}" + (f" ({sweep} sweep)" if sweep else "")


def scene_ranges(records):
    """{scene: (xmin, xmax, ymin, ymax)} over every plottable run of the scene, widened by a
    fifth of a decade: a scene's plots (one per driver x backend) share their axes, so the
    same place on two of them means the same frame time and error."""
    out = {}
    for rec in records:
        p = point(rec)
        if not p:
            continue
        ms, err = p[0], max(p[1], PLOT_ERROR_FLOOR)
        times = [t for t in (num(x) for x in rec["result"].get("frame_ms_all", []) or []) if t]
        lo, hi = min(times + [ms]), max(times + [ms])
        r = out.get(rec["scene"], (lo, hi, err, err))
        out[rec["scene"]] = (min(r[0], lo), max(r[1], hi), min(r[2], err), max(r[3], err))
    pad = 10 ** 0.2
    return {sc: (a / pad, b * pad, c / pad, d * pad) for sc, (a, b, c, d) in out.items()}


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


def plot_header(term, title, ranges, keys):
    """The settings of a plot whose key holds the labels `keys`: below the plot (beside it,
    long labels ran into the plot), in two columns where two of the longest label fit the
    960 px, else one; the picture
    grows by a row of the key per row (bmargin in character heights: tic labels, the x label,
    then the key's rows)."""
    longest = max((len(k) for k in keys), default=0)
    # gnuplot sets its own columns (maxcols only caps them) from its own estimate of the text's
    # width, wider than the drawn text: 9 px a character is on the safe side (measured: a
    # 61-character label gave one column where 6.5 px had promised two, and the key ran into
    # the plot).
    cols = 2 if 2 * (longest + 8) * 9 <= 900 else 1
    rows = -(-len(keys) // cols)
    height = 560 + 17 * rows
    lines = [
        f"set terminal {term} size 960,{height} noenhanced"
        + (" font ',10'" if term == "pngcairo" else ""),
        "set title " + gp_str(title),
        "set logscale xy",
        "set xlabel 'frame time, ms (median; bars: min-max)'",
        "set ylabel 'edge RMSE vs reference (exact box unless named)'",
        "set grid xtics ytics mxtics mytics",
        f"set key below left Left reverse maxcols {cols} samplen 3",
        f"set bmargin {4 + rows + 1}",
    ]
    if ranges:
        lines += [f"set xrange [{ranges[0]:.6g}:{ranges[1]:.6g}]",
                  f"set yrange [{ranges[2]:.6g}:{ranges[3]:.6g}]"]
    return lines


def write_plot(exe, term, path, title, recs, sweeps_by_name, ranges=None, reference="exact-box"):
    """One scene on one driver and backend: a line per series of each sample, and the front.
    Returns (error text or None, the series' labels)."""
    series = {}
    for rec in recs:
        series.setdefault(series_key(rec, sweeps_by_name[rec["sample"]]), []).append(rec)
    lines, plots, labels = [], [], []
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
        kinds = sorted({reference_of(r) for r in rs} - {reference})
        if kinds:
            label += " (vs " + ", ".join(kinds) + ")"
        plots.append(f"$s{i} using 1:2:3:4 with xerrorbars pt {i % 13 + 1} lc {i + 1} notitle")
        plots.append(f"$s{i} using 1:2 with linespoints pt {i % 13 + 1} lc {i + 1} "
                     f"title {gp_str(label)}")
        labels.append(label)
    front = pareto_front(recs, reference)
    lines.append("$front << EOD")
    for r in front:
        ms, err = point(r)
        lines.append(f"{ms:.6g} {max(err, PLOT_ERROR_FLOOR):.6g}")
    lines.append("EOD")
    front_label = "Pareto front" + ("" if reference == "exact-box" else f" (vs {reference})")
    plots.append(f"$front using 1:2 with steps lw 2 dt 2 lc rgb 'black' title {gp_str(front_label)}")
    plots.append("$front using 1:2 with points pt 6 ps 2.2 lw 2 lc rgb 'black' notitle")
    lines.append("plot " + ", \\\n     ".join(plots))
    header = plot_header(term, title, ranges, labels + [front_label])
    return run_gnuplot(exe, header + lines, path), labels


def write_front_plot(exe, term, path, title, groups, ranges=None, reference="exact-box"):
    """One scene, every driver x backend: each one's Pareto front as a labelled staircase (the
    least error each reaches at each frame time), so drivers compare at a glance. groups:
    {(driver, backend): runs}. Returns (error text or None, the series' labels)."""
    lines, plots, labels = [], [], []
    for i, ((driver, backend), recs) in enumerate(groups.items()):
        front = pareto_front(recs, reference)
        if not front:
            continue
        lines.append(f"$f{i} << EOD")
        for r in front:
            ms, err = point(r)
            lines.append(f"{ms:.6g} {max(err, PLOT_ERROR_FLOOR):.6g}")
        lines.append("EOD")
        label = f"{group_label(driver, backend, recs)} (Pareto front, {len(front)} runs)"
        # Dash type by driver, colour and point by driver x backend: a driver's backends
        # look alike, drivers do not.
        dt = 1 + sorted({d for d, _ in groups}).index(driver)
        plots.append(f"$f{i} using 1:2 with steps lw 2 dt {dt} lc {i + 1} notitle")
        plots.append(f"$f{i} using 1:2 with points pt {i % 13 + 1} ps 1.5 lc {i + 1} "
                     f"title {gp_str(label)}")
        labels.append(label)
    if not plots:
        return f"no run judged against {reference}", labels
    lines.append("plot " + ", \\\n     ".join(plots))
    return run_gnuplot(exe, plot_header(term, title, ranges, labels) + lines, path), labels


def write_plots(report_dir, records, sweeps):
    """Writes plot_<scene>_<driver>_<backend>.png per group and, for a scene seen by more than
    one driver or backend, plot_<scene>_fronts.png comparing them. Returns the list of plots,
    each {"scene", "driver", "backend" (None for the comparison), "status" ("ok"/"error"),
    "file" or "reason", "series": [labels]}, in page order: a scene's comparison first."""
    exe, term = gnuplot_terminal()
    by_name = {s["program"]: s for s in sweeps}
    ranges = scene_ranges(records)
    refs = scene_references(records)
    groups = plot_groups(records)
    scenes = {}
    for (scene, driver, backend), recs in groups.items():
        scenes.setdefault(scene, {})[(driver, backend)] = recs
    out = []

    def entry(scene, driver, backend, rel, err, labels):
        e = {"scene": scene, "driver": driver, "backend": backend, "series": labels}
        e.update({"status": "error", "reason": err} if err else {"status": "ok", "file": rel})
        out.append(e)

    for scene, per_group in scenes.items():
        if not exe:
            for driver, backend in per_group:
                entry(scene, driver, backend, None, "gnuplot with a png terminal not found", [])
            continue
        if len(per_group) > 1:
            rel = f"plot_{safe_name(scene)}_fronts.png"
            err, labels = write_front_plot(
                exe, term, report_dir / rel,
                f"{scene}: the best error at each frame time, per driver and backend"
                + ("" if refs[scene] == "exact-box" else f" (vs {refs[scene]})"),
                per_group, ranges.get(scene), refs[scene])
            entry(scene, None, None, rel, err, labels)
        for (driver, backend), recs in per_group.items():
            rel = f"plot_{safe_name(scene)}_{safe_name(driver)}_{safe_name(backend)}.png"
            err, labels = write_plot(
                exe, term, report_dir / rel,
                f"{scene} on {group_label(driver, backend, recs)}: edge error against frame time",
                recs, by_name, ranges.get(scene), refs[scene])
            entry(scene, driver, backend, rel, err, labels)
    return out
