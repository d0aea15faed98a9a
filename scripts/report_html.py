"""index.html: the page's sections built from the records, and the page itself (html_page):
what a technique does first (the speed-error plots, one image row per technique), then the
tables (fastest technique per error level, every run), then the skips, the performance targets
and the studies."""

import html
import json
import os

from report_common import dig, driver_of, fmt_num, num
from report_plots import (front_indices, group_label, plot_groups, point, reference_of,
                          scene_reference_counts, scene_references)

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
.showcase figcaption { width: 0; min-width: 100%; } /* a caption wraps to its image's width */
.plots { display: flex; flex-wrap: wrap; gap: 12px; }
figure { margin: 0; } figcaption { font-size: 12px; text-align: center; }
img.plot { width: 640px; }
img.px { image-rendering: pixelated; border: 1px solid #999; }
.pass { color: #070; font-weight: bold; } .fail { color: #b00; font-weight: bold; }
code { font-size: 12px; }
/* The heatmap's colour legend under the diff image: the ramp from just above the noise floor
   to the full scale, ticks at the ramp's stops. width 0 + min-width 100%: it takes the
   heatmap's width and never widens its column. */
.legend { margin-top: 4px; font-size: 10px; width: 0; min-width: 100%; }
.legend .strip { height: 12px; border: 1px solid #999; }
.legend .ticks { position: relative; height: 13px; }
.legend .ticks span { position: absolute; transform: translateX(-50%); white-space: nowrap; }
.legend .ticks span.first { transform: none; } .legend .ticks span.last { transform: translateX(-100%); }
.legend .floor { display: inline-block; width: 10px; height: 10px; background: #000;
                 vertical-align: middle; }
"""

# The --diff-out heatmap's scale and colour ramp, for the legend: common/app/sample_app.h
# (kDiffFullScale, kDiffNoiseFloor) and common/image/compare.cpp (ramp, diff_heatmap: an error
# e above the floor maps to t = 0.10 + 0.90 min(e / scale, 1), at or below it to black).
# tests/test_report_page.py checks that these copies equal the C++ ones. A run's JSON carries
# the scale and floor it used (diff_scale, diff_noise_floor); the legend takes those first.
DIFF_FULL_SCALE = 0.25
DIFF_NOISE_FLOOR = 0.51 / 255
RAMP_STOPS = [(0.00, (0.00, 0.00, 0.00)), (0.10, (0.05, 0.05, 0.45)), (0.35, (0.45, 0.10, 0.75)),
              (0.60, (0.90, 0.15, 0.35)), (0.85, (1.00, 0.85, 0.10)), (1.00, (1.00, 1.00, 1.00))]
RAMP_START = 0.10  # diff_heatmap's t for an error just above the floor

# What each reference kind a program names (its JSON "reference") is, for table headings.
REFERENCE_WORDS = {
    "exact-box": "exact area coverage per pixel, box filter",
    "exact-shutter-box": "exact coverage integrated over the shutter interval, box in time",
    "filtered-tent": "exact coverage through a tent filter",
    "filtered-gaussian": "exact coverage through a gaussian filter",
    "composited-area-over": "exact line areas composited with over blending",
    "composited-area-add": "exact line areas composited with additive blending",
}


def esc(x):
    return html.escape("" if x is None else str(x))


def td_num(x, digits=4):
    return f'<td class="n">{esc(fmt_num(x, digits))}</td>'


def img_tag(rel, alt, width=None, height=None, scale=2):
    size = ""
    if width and height:
        size = f' width="{int(width) * scale}" height="{int(height) * scale}"'
    return f'<img class="px" src="{esc(rel)}" alt="{esc(alt)}"{size}>'


def reference_text(kind):
    """ "exact-shutter-box (exact coverage integrated over the shutter ...)" or the bare kind."""
    words = REFERENCE_WORDS.get(kind)
    return f"{kind} ({words})" if words else str(kind)


def css_rgb(c):
    return "rgb(" + ", ".join(str(round(255 * x)) for x in c) + ")"


def legend_ticks(scale):
    """[(fraction along the strip, error)] at the ramp's stops above its start: where the
    colour turns, so a reader can name the error of each hue."""
    return [((t - RAMP_START) / (1 - RAMP_START), scale * (t - RAMP_START) / (1 - RAMP_START))
            for t, _ in RAMP_STOPS if t >= RAMP_START]


def html_legend(scale=DIFF_FULL_SCALE, floor=DIFF_NOISE_FLOOR):
    """The colour legend of a heatmap drawn with full scale `scale` and noise floor `floor`: a
    CSS strip whose gradient has the ramp's stops, the error at each stop under it, and the
    black of errors at or under the floor."""
    stops = ", ".join(f"{css_rgb(c)} {100 * (t - RAMP_START) / (1 - RAMP_START):.2f}%"
                      for t, c in RAMP_STOPS if t >= RAMP_START)
    ticks = legend_ticks(scale)
    spans = []
    for i, (f, e) in enumerate(ticks):
        cls = ' class="first"' if i == 0 else ' class="last"' if i == len(ticks) - 1 else ""
        text = "0" if i == 0 else (f"&ge;{e:.3g}" if i == len(ticks) - 1 else f"{e:.3g}")
        spans.append(f'<span{cls} style="left: {100 * f:.2f}%">{text}</span>')
    return (f'<div class="legend" data-scale="{scale:.6g}" data-floor="{floor:.6g}">'
            f'<div class="strip" style="background: linear-gradient(to right, {stops})"></div>'
            f'<div class="ticks">{"".join(spans)}</div>'
            f'<div><span class="floor"></span> &le; {floor:.2g} ({floor * 255:.2g}/255): none; '
            f"white: {scale:g} or more</div></div>")


def showcase_runs(sweep, records):
    """The sweep's ok showcase runs in run order (the default driver and backend first)."""
    return [rec for rec in records if rec["sample"] == sweep["program"] and rec["showcase"]
            and rec["status"] == "ok"]


def image_row(rec):
    """aliased | technique | reference | difference (with its legend) of one run."""
    r = rec["result"]
    w, h = r.get("width"), r.get("height")
    scale = 2 if (w or 0) <= 256 else 1  # small windows: show the pixels
    captions = [("aliased", "aliased (1 sample at the pixel centre)"),
                ("out", f"technique: {rec['sample']}"),
                ("ref", f"reference: {r.get('reference', '')}"),
                ("diff", "difference |technique - reference|")]
    parts = ['<div class="showcase">']
    for kind, cap in captions:
        if kind not in rec["images"]:
            continue
        legend = ""
        if kind == "diff":
            scale, floor = num(r.get("diff_scale")), num(r.get("diff_noise_floor"))
            legend = html_legend(DIFF_FULL_SCALE if scale is None or scale <= 0 else scale,
                                 DIFF_NOISE_FLOOR if floor is None else floor)
        parts.append(f"<figure>{img_tag(rec['images'][kind], cap, w, h, scale)}{legend}"
                     f"<figcaption>{esc(cap)}</figcaption></figure>")
    parts.append("</div>")
    return "\n".join(parts)


def run_summary(rec):
    r = rec["result"]
    return (f"{esc(group_label(driver_of(rec), rec['backend']))} "
            f"({esc(r.get('renderer', ''))}): "
            f"{esc(fmt_num(r.get('frame_ms'), 4))} ms, edge RMSE "
            f"{esc(fmt_num(dig(r, 'metrics', 'edge', 'rmse'), 4))} against "
            f"{esc(r.get('reference', ''))} ({run_link(rec)})")


def html_showcase(sweep, records):
    """One image row for the technique: its showcase run on the first driver and backend that
    ran it; the same settings on the other drivers and backends as a line each, with links to
    their images (one row per technique keeps the pictures before the tables short)."""
    runs = showcase_runs(sweep, records)
    if not runs:
        return "<p>No showcase run succeeded.</p>"
    first = runs[0]
    parts = [f"<p>Scene <b>{esc(first['scene'])}</b>, {esc(first['settings'])}; "
             f"{run_summary(first)}</p>", image_row(first)]
    if len(runs) > 1:
        parts.append("<p>The same run elsewhere:</p><ul>")
        names = [("aliased", "aliased"), ("out", "technique"), ("ref", "reference"),
                 ("diff", "difference")]
        for rec in runs[1:]:
            links = ", ".join(f'<a href="{esc(rec["images"][k])}">{n}</a>' for k, n in names
                              if k in rec["images"])
            parts.append(f"<li>{run_summary(rec)}: {links}</li>")
        parts.append("</ul>")
    return "\n".join(parts)


def html_run_table(recs, fronts):
    rows = ["<table><tr><th>#</th><th>driver</th><th>backend</th><th>scene</th><th>settings</th><th>spp</th>"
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
            f'<tr class="{cls}" id="run{rec["index"]}"><td class="n">{rec["index"]}</td>'
            f'<td>{esc(driver_of(rec))}</td>'
            f'<td>{esc(rec["backend"])}</td>'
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


def none_text(recs, reference):
    """What an empty cell of a level table says: none of the group's runs is judged against the
    scene's reference (another driver's sweep has the runs that are), or none is good enough."""
    if not any(reference_of(r) == reference for r in recs):
        return f"no run judged against {esc(reference)}"
    return "no run reaches it"


def run_link(rec):
    """#N linked to the run's row in its sample's table."""
    return f'<a href="#run{rec["index"]}">#{rec["index"]}</a>'


def fastest_at_levels(recs, thresholds, reference="exact-box"):
    """For each threshold the fastest ok run judged against `reference` whose edge RMSE is at
    most it (or None)."""
    out = []
    for t in thresholds:
        best = None
        for r in recs:
            p = point(r) if reference_of(r) == reference else None
            if p and p[1] <= t and (best is None or (p[0], r["index"]) < (point(best)[0], best["index"])):
                best = r
        out.append((t, best))
    return out


def left_out_text(scene, counts, reference):
    """What a scene's tables leave out: the runs judged against another reference than the
    tables' (a different target image: tent and gaussian filters, composited lines)."""
    others = {k: n for k, n in counts.get(scene, {}).items() if k != reference}
    if not others:
        return ""
    return ("<p>Not in these tables (judged against another reference, so a different target "
            "image; see the plots): " + "; ".join(
                f"{n} runs against {esc(k)}" for k, n in sorted(others.items())) + ".</p>")


def level_table_open(scene, reference, group=""):
    """The <table> tag of a level table: the page test reads scene, group and reference."""
    return (f'<table class="levels" data-scene="{esc(scene)}" data-group="{esc(group)}" '
            f'data-reference="{esc(reference)}">')


def html_driver_levels(scene, per_group, thresholds, reference):
    """For a scene seen by more than one driver or backend, one table: a row per level, a
    column per driver x backend with the fastest run that reaches it there: which driver gives
    which error at which cost, side by side."""
    if len(per_group) < 2:
        return ""
    parts = [f"<h4>{esc(scene)}: every driver and backend, against {esc(reference)}</h4>",
             level_table_open(scene, reference) + "<tr><th>edge RMSE &le;</th>" + "".join(
                 f"<th>{esc(group_label(d, b, rs))}</th>" for (d, b), rs in per_group.items())
             + "</tr>"]
    best = {k: dict(fastest_at_levels(recs, thresholds, reference))
            for k, recs in per_group.items()}
    for t in thresholds:
        cells = []
        for k in per_group:
            r = best[k][t]
            cells.append(f"<td>{none_text(per_group[k], reference)}</td>" if r is None else
                         f'<td title="{esc(r["settings"])}">{esc(fmt_num(point(r)[0], 4))} ms: '
                         f'{esc(r["sample"])} ({run_link(r)})</td>')
        parts.append(f'<tr><td class="n">{t:g}</td>' + "".join(cells) + "</tr>")
    parts.append("</table>")
    return "\n".join(parts)


def html_group_levels(scene, driver, backend, recs, thresholds, reference):
    """One scene on one driver and backend: per level the fastest run and its settings."""
    renderer = next((r["result"].get("renderer") for r in recs
                     if r["result"].get("renderer")), "")
    group = group_label(driver, backend, recs)
    parts = [f"<h4>{esc(scene)} on {esc(group)}"
             + (f" <small>({esc(renderer)})</small>" if renderer else "")
             + f", against {esc(reference)}</h4>",
             level_table_open(scene, reference, group_label(driver, backend))
             + "<tr><th>edge RMSE &le;</th><th>fastest run</th><th>settings</th>"
             "<th>frame ms</th><th>edge RMSE</th></tr>"]
    for t, r in fastest_at_levels(recs, thresholds, reference):
        if r is None:
            parts.append(f'<tr><td class="n">{t:g}</td>'
                         f'<td colspan="4">{none_text(recs, reference)}</td></tr>')
        else:
            parts.append(f'<tr><td class="n">{t:g}</td><td>{esc(r["sample"])} ({run_link(r)})</td>'
                         f'<td>{esc(r["settings"])}</td>' + td_num(r["result"].get("frame_ms"))
                         + td_num(point(r)[1]) + "</tr>")
    parts.append("</table>")
    return "\n".join(parts)


def html_levels(records, thresholds):
    """Per scene: the reference its tables judge against (the one most of its runs are judged
    against: a motion scene's is the shutter one), the side-by-side table of its drivers and
    backends, then one table per driver and backend."""
    groups = plot_groups(records)
    if not groups:
        return "<p>No successful runs.</p>"
    refs = scene_references(records)
    counts = scene_reference_counts(records)
    scenes = {}
    for (scene, driver, backend), recs in groups.items():
        scenes.setdefault(scene, {})[(driver, backend)] = recs
    parts = []
    for scene, per_group in scenes.items():
        ref = refs[scene]
        parts.append(f'<h3 id="levels-{esc(scene)}">Scene {esc(scene)}: judged against '
                     f"{esc(reference_text(ref))}</h3>")
        parts.append(left_out_text(scene, counts, ref))
        parts.append(html_driver_levels(scene, per_group, thresholds, ref))
        for (driver, backend), recs in per_group.items():
            parts.append(html_group_levels(scene, driver, backend, recs, thresholds, ref))
    return "\n".join(p for p in parts if p)


def html_unplotted(records, plots):
    """A line per scene, driver and backend that has runs but no plot (every run skipped or
    failed: softpipe's motion_blur needs GL 4.2), so a driver missing from a scene's
    comparison is explained, not just absent."""
    plotted = {(p["scene"], p["driver"], p["backend"]) for p in plots}
    missing = {}
    for r in records:
        key = (r["scene"], driver_of(r), r["backend"])
        if key not in plotted:
            c = missing.setdefault(key, {"skipped": 0, "error": 0, "ok": 0})
            c[r["status"]] += 1
    lines = [f"<li>{esc(scene)} on {esc(group_label(d, b))}: {c['skipped']} runs skipped, "
             f"{c['error']} failed (see <a href=\"#skipped\">Skipped runs</a>"
             + (", Errors" if c["error"] else "") + ")</li>"
             for (scene, d, b), c in missing.items()]
    return ("<p>Not plotted (no run gave a frame time and an edge error):</p><ul>" + "".join(lines) + "</ul>") if lines else ""


def html_plots(plots, records=()):
    """plots: report_plots.write_plots' list."""
    if not plots:
        return "<p>No plots (no successful runs).</p>"
    parts = [html_unplotted(records, plots), '<div class="plots">']
    for p in plots:
        what = (f"{p['scene']}: Pareto fronts of every driver and backend" if p["driver"] is None
                else f"{p['scene']} on {group_label(p['driver'], p['backend'])}")
        if p["status"] == "ok":
            parts.append(f'<figure><img class="plot" src="{esc(p["file"])}" alt="{esc(what)}">'
                         f"<figcaption>{esc(what)}</figcaption></figure>")
        else:
            parts.append(f"<p>Plot for {esc(what)} not drawn: {esc(p['reason'])}</p>")
    parts.append("</div>")
    return "\n".join(parts)


def html_skipped(records):
    """The skipped runs grouped by driver, backend and reason: a driver without a capability
    (softpipe: GL_MAX_SAMPLES 1, GL 3.3) skips whole columns of a sweep, and the reason says
    which; they are not errors."""
    groups = {}
    for r in records:
        if r["status"] == "skipped":
            key = (driver_of(r), r["backend"], r["sample"], r["reason"])
            groups.setdefault(key, []).append(r)
    if not groups:
        return "<p>No run was skipped.</p>"
    rows = ["<table><tr><th>driver</th><th>backend</th><th>sample</th><th>runs</th>"
            "<th>reason</th></tr>"]
    for (driver, backend, sample, reason), rs in groups.items():
        nums = ", ".join(run_link(r) for r in rs[:8]) + (
            ", ..." if len(rs) > 8 else "")
        rows.append(f'<tr class="skipped"><td>{esc(driver)}</td><td>{esc(backend)}</td>'
                    f'<td>{esc(sample)}</td><td>{len(rs)}: {nums}</td>'
                    f"<td>{esc(reason)}</td></tr>")
    rows.append("</table>")
    return "\n".join(rows)


def html_perf(report_dir, perf):
    if not perf:
        return "<p>perf_targets was not run.</p>"
    drivers = sorted({driver_of(e) for e in perf})
    parts = [f"<p>Run on the report's default driver only ({esc(', '.join(drivers))}): the "
             "targets are budgets for the driver a user gets; the sweeps above compare the "
             "drivers.</p>"]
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
        parts.append(f'<h3>{esc(group_label(driver_of(entry), b))}</h3><p>{esc(conf)} '
                     f'(<a href="{esc(entry["file"])}">json</a>)</p>')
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
# The page


def drivers_text(meta, records):
    """"llvmpipe (llvmpipe (LLVM 15.0.6, 256 bits)) on osmesa, egl; softpipe (softpipe) on egl"."""
    drivers = meta.get("drivers") or [
        {"name": d, "backends": meta["backends"], "renderer": None}
        for d in dict.fromkeys(driver_of(r) for r in records)]
    return "; ".join(f"{d['name']}" + (f" ({d['renderer']})" if d.get("renderer") else "")
                     + f" on {', '.join(d['backends'])}"
                     + (f" ({d['sweep']} sweep)" if d.get("sweep") else "") for d in drivers)


def html_intro(meta, records):
    counts = {s: sum(1 for r in records if r["status"] == s) for s in ("ok", "skipped", "error")}
    by_driver = {}
    for r in records:
        c = by_driver.setdefault(driver_of(r), {"ok": 0, "skipped": 0, "error": 0, "cpu_s": 0.0})
        c[r["status"]] += 1
        c["cpu_s"] += r.get("cpu_s") or 0.0
    return (
        f"<p>{esc(meta['mode'])} sweep; Mesa drivers (GALLIUM_DRIVER, renderer) and backends: "
        f"{esc(drivers_text(meta, records))}; "
        f"{len(records)} runs: {counts['ok']} ok, {counts['skipped']} skipped, "
        f"{counts['error']} errors; {meta['elapsed_s']:.0f} s ("
        + esc(", ".join(f"{d}: {c['ok']} ok, {c['skipped']} skipped, {c['error']} errors, "
                        f"{c['cpu_s']:.0f} CPU s" for d, c in by_driver.items()))
        + "). Every sweep is run once per driver and backend; perf_targets and the studies "
        f"on the default driver ({esc(meta.get('default_driver', 'default'))}) only. "
        "Each run's error is measured against the reference its program names (results.csv, "
        "column reference): the exact area-coverage one (exact-box), a filtered one for "
        "tent/gaussian, the shutter-integrated one for motion blur, composited line areas for "
        "the line samples. \"edge\" = pixels the reference sees partly covered. Frame time is "
        "the median of the --repeat timed frames. Data: <a href=\"results.csv\">results.csv</a>, "
        "<a href=\"results.json\">results.json</a>.</p>")


def html_errors(records):
    bad = [r for r in records if r["status"] == "error"]
    if not bad:
        return ""
    return "\n".join(["<h2>Errors</h2><ul>"] + [
        f"<li>#{r['index']} {esc(r['sample'])} {esc(driver_of(r))} {esc(r['backend'])} "
        f"{esc(r['scene'])} {esc(r['settings'])}: {esc(r['reason'])}</li>" for r in bad]
        + ["</ul>"])


def html_page(report_dir, meta, records, sweeps, plots, perf):
    """The whole of index.html."""
    # report_bench and report_studies build on this module (esc, td_num): imported here.
    from report_bench import html_ref_bench
    from report_studies import html_flicker_study, html_pattern_study
    fronts = front_indices(records)
    body = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        "<title>aa-suite: speed against error</title>", f"<style>{CSS}</style></head><body>",
        "<h1>aa-suite: speed against error</h1>", html_intro(meta, records), html_errors(records),
        '<h2 id="plots">Error against frame time</h2>',
        "<p>Log-log, one plot per scene, driver and backend, on the scene's common "
        "axes; one line per series, its points along the first axis of the "
        "sample's sweep; circles on the dashed staircase are the Pareto front (no other "
        "run of that driver and backend is both faster and more accurate, against the "
        "scene's reference; those rows are green in the run tables). A scene seen by several "
        "drivers or backends first gets a plot of their fronts together.</p>",
        html_plots(plots, records),
        '<h2 id="images">Each technique: aliased, technique, reference, difference</h2>',
        "<p>One run per technique (its sweep's showcase settings) on the first driver and "
        "backend that ran it. The difference is the largest channel error of each pixel, "
        "on the same colour scale for every technique (legend under each heatmap).</p>",
    ]
    for sw in sweeps:
        body.append(f'<h3 id="{esc(sw["program"])}">{esc(sw["title"])}</h3>')
        if sw["description"]:
            body.append(f"<p>{esc(sw['description'])}</p>")
        body.append(html_showcase(sw, records))
    body += [
        '<h2 id="levels">Fastest technique for each error level</h2>',
        "<p>Per scene, driver and backend: the lowest median frame time whose edge RMSE is at "
        "most the level, among the runs judged against the scene's reference: the one most "
        "of its runs are judged against (a motion scene's is the shutter-integrated one), "
        "named in each heading. First the drivers and backends side by side, then each with "
        "the run's settings.</p>",
        html_levels(records, meta["thresholds"]),
        '<h2 id="runs">Every run</h2>',
    ]
    for sw in sweeps:
        recs = [r for r in records if r["sample"] == sw["program"]]
        body.append(f'<h3 id="{esc(sw["program"])}-runs">{esc(sw["title"])}</h3>')
        body.append(html_run_table(recs, fronts))
    body += [
        '<h2 id="skipped">Skipped runs</h2>',
        "<p>A run skips (exit 77) when the driver or backend lacks what it needs; "
        "the reason is the program's. These are not errors.</p>",
        html_skipped(records),
        "<h2>Performance targets (perf_targets)</h2>", html_perf(report_dir, perf),
        '<h2 id="ref_bench">The exact reference against cairo (ref_bench)</h2>',
        html_ref_bench(report_dir, meta.get("ref_bench")),
        '<h2 id="pattern_study">Pattern study: where to put the samples (10.2)</h2>',
        html_pattern_study(report_dir, meta),
        '<h2 id="flicker_study">Flicker study: a moving quarter-pixel fragment (10.3)</h2>',
        html_flicker_study(report_dir, meta),
    ]
    hard = html_hard_cases(report_dir)
    if hard is not None:
        body += ["<h2>Hard cases</h2>", hard]
    body.append("</body></html>")
    return "\n".join(b for b in body if b) + "\n"
