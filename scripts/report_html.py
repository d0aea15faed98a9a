"""index.html: the page's sections built from the records."""

import html
import json
import os

from report_common import dig, driver_of, fmt_num, num
from report_plots import group_label, plot_groups, point, reference_of, scene_references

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
        parts.append(f"<p>{esc(group_label(driver_of(rec), rec['backend']))} "
                     f"({esc(r.get('renderer', ''))}), scene "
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


def html_driver_levels(groups, thresholds, refs):
    """Per scene seen by more than one driver or backend, one table: a row per level, a column
    per driver x backend with the fastest run that reaches it there: which driver gives which
    error at which cost, side by side."""
    scenes = {}
    for (scene, driver, backend), recs in groups.items():
        scenes.setdefault(scene, {})[(driver, backend)] = recs
    parts = []
    for scene, per_group in scenes.items():
        if len(per_group) < 2:
            continue
        parts.append(f"<h3>{esc(scene)}: every driver and backend"
                     + ("" if refs[scene] == "exact-box" else f" (vs {esc(refs[scene])})") + "</h3>")
        parts.append("<table><tr><th>edge RMSE &le;</th>" + "".join(
            f"<th>{esc(group_label(d, b, rs))}</th>" for (d, b), rs in per_group.items()) + "</tr>")
        best = {k: dict(fastest_at_levels(recs, thresholds, refs[scene]))
                for k, recs in per_group.items()}
        for t in thresholds:
            cells = []
            for k in per_group:
                r = best[k][t]
                cells.append(f"<td>{none_text(per_group[k], refs[scene])}</td>" if r is None else
                             f'<td title="{esc(r["settings"])}">{esc(fmt_num(point(r)[0], 4))} ms: '
                             f'{esc(r["sample"])} ({run_link(r)})</td>')
            parts.append(f'<tr><td class="n">{t:g}</td>' + "".join(cells) + "</tr>")
        parts.append("</table>")
    return "\n".join(parts)


def html_levels(records, thresholds):
    groups = plot_groups(records)
    if not groups:
        return "<p>No successful runs.</p>"
    refs = scene_references(records)
    parts = [html_driver_levels(groups, thresholds, refs)]
    for (scene, driver, backend), recs in groups.items():
        renderer = next((r["result"].get("renderer") for r in recs
                         if r["result"].get("renderer")), "")
        parts.append(f"<h3>{esc(scene)} on {esc(group_label(driver, backend, recs))}"
                     + (f" <small>({esc(renderer)})</small>" if renderer else "")
                     + ("" if refs[scene] == "exact-box" else f" (vs {esc(refs[scene])})")
                     + "</h3>")
        parts.append("<table><tr><th>edge RMSE &le;</th><th>fastest run</th><th>settings</th>"
                     "<th>frame ms</th><th>edge RMSE</th></tr>")
        for t, r in fastest_at_levels(recs, thresholds, refs[scene]):
            if r is None:
                parts.append(f'<tr><td class="n">{t:g}</td>'
                             f'<td colspan="4">{none_text(recs, refs[scene])}</td></tr>')
            else:
                parts.append(f'<tr><td class="n">{t:g}</td><td>{esc(r["sample"])} ({run_link(r)})</td>'
                             f'<td>{esc(r["settings"])}</td>' + td_num(r["result"].get("frame_ms"))
                             + td_num(point(r)[1]) + "</tr>")
        parts.append("</table>")
    return "\n".join(parts)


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
