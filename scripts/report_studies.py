"""Studies: pattern_study and flicker_study, run into the report folder and read back as page sections."""

import csv
import json
from pathlib import Path

from report_common import fmt_num, num
from report_running import run_tool, tool_progress
from report_plots import gnuplot_terminal, gp_str, run_gnuplot
from report_html import esc, td_num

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


def run_studies(bin_dir, report_dir, quick, timeout, driver=None, env=None):
    """Runs each study tool into report_dir on one driver (the report's default one); returns
    [{name, driver, status, reason, wall_s, args}]."""
    out = []
    for name, spec in STUDIES.items():
        args = spec["quick" if quick else "full"]
        r = run_tool([str(Path(bin_dir) / name), "--out", str(report_dir), *args],
                     [report_dir / f for f in spec["files"]], timeout, env)
        entry = {"name": name, "driver": driver, "status": r["status"], "reason": r["reason"],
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
