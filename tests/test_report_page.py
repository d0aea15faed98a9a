#!/usr/bin/env python3
"""End-to-end test of scripts/report.py: runs the quick sweep into a temporary folder, checks
that results.csv has exactly one row per planned run and no errors, then opens index.html in
headless Chromium and checks that every <img> loaded (naturalWidth > 0).

The drivers: the report runs every sweep per Mesa driver (--drivers, default auto: llvmpipe,
plus softpipe on egl where a probe gets it). Every row names its driver, and a row's renderer
must be that driver's. When softpipe answers a probe made here directly (not through the
report's workers), the plan must have softpipe runs, one at least must succeed with renderer
"softpipe", its skipped runs must carry their reason onto the page, and the plots must have
a softpipe plot and a softpipe series in a scene's comparison of fronts. And --plan checks
that NAME:BACKEND@quick gives that driver the quick sweep in a full report (auto's softpipe).

The page's shape: the speed-error plots and one image row per technique (aliased, technique,
reference, difference) come before every table; each "fastest technique per error level"
table is judged against the reference most of its scene's runs use (named in its heading),
and its cells are what an independent pass over results.json finds; a motion scene's table
(shutter reference) has a run reaching a level; every heatmap has a colour legend, drawn in
the browser, with the scale and ramp of the C++ heatmap (checked first, without running
anything).

    test_report_page.py --bin BUILD/bin [--source SRC] [--keep DIR] [--drivers SPEC]

Exit 0 pass, 1 fail (naming the broken image or missing row), 77 skip (no Chromium, or no
backend could run anything: then there is no page with images to check).
"""

import argparse
import csv
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

# Injected into a copy of index.html: after the load event (every <img> has settled, loaded or
# failed) it writes the list of images that did not decode into the DOM for --dump-dom to show.
CHECK_SCRIPT = """
<script>
window.addEventListener('load', function () {
  var bad = [];
  var imgs = document.images;
  for (var i = 0; i < imgs.length; ++i) {
    if (!imgs[i].complete || imgs[i].naturalWidth === 0) bad.push(imgs[i].getAttribute('src'));
  }
  var out = document.createElement('pre');
  out.id = 'aa-img-check';
  // An image row wider than the window (the page is opened 1400 px wide, WINDOW_WIDTH) cuts
  // its last column, the diff heatmap: every showcase image must end inside the window.
  var cut = [];
  var width = document.documentElement.clientWidth;
  var rows = document.querySelectorAll('.showcase img');
  for (var k = 0; k < rows.length; ++k) {
    if (rows[k].getBoundingClientRect().right > width + 0.5) cut.push(rows[k].getAttribute('src'));
  }
  // Every heatmap (a showcase *.diff.png) carries its legend in its figure, drawn at least
  // half the image's width with the ramp as a gradient.
  var nolegend = [];
  for (var j = 0; j < rows.length; ++j) {
    var src = rows[j].getAttribute('src') || '';
    if (!/\.diff\.png$/.test(src)) continue;
    var fig = rows[j].closest('figure');
    var leg = fig && fig.querySelector('.legend .strip');
    var w = leg ? leg.getBoundingClientRect().width : 0;
    var bg = leg ? getComputedStyle(leg).backgroundImage : '';
    if (!leg || w < 0.5 * rows[j].getBoundingClientRect().width || bg.indexOf('gradient') < 0)
      nolegend.push(src);
  }
  out.textContent = 'AA_IMG_CHECK ' + JSON.stringify({total: imgs.length, broken: bad, cut: cut,
                                                      nolegend: nolegend,
                                                      width: width}) + ' END';
  document.body.appendChild(out);
});
</script>
"""

# The narrowest window the report is laid out for (its image rows overflowed 1400 px).
WINDOW_WIDTH = 1400

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--allow-file-access-from-files"]


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def skip(msg):
    print(f"SKIP: {msg}")
    sys.exit(77)


def find_chromium():
    for name in ("chromium", "chromium-browser"):
        exe = shutil.which(name)
        if exe:
            return exe
    return None


def check_csv(report_dir, plan):
    with open(report_dir / "results.csv", newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    if "driver" not in (reader.fieldnames or []):
        fail("results.csv has no driver column")
    key = lambda d: (d["sample"], d["driver"], d["backend"], d["scene"], d["settings"])
    want = [key(r) for r in plan]
    have = [key(r) for r in rows]
    missing = [k for k in want if k not in have]
    if missing:
        fail(f"results.csv lacks the row for planned run {' '.join(missing[0])}")
    extra = [k for k in have if k not in want or have.count(k) > 1]
    if extra:
        fail(f"results.csv has an unplanned or duplicate row {' '.join(extra[0])}")
    errors = [r for r in rows if r["status"] not in ("ok", "skipped")]
    if errors:
        r = errors[0]
        fail(f"run {key(r)} ended with status {r['status']}: {r['reason']}")
    for r in rows:
        if r["status"] == "ok" and not (report_dir / r["image"]).is_file():
            fail(f"results.csv names image {r['image']}, which does not exist")
    return rows


def probe_softpipe(bin_dir, plan):
    """The renderer a direct softpipe run on egl gets (the plan's first sample, --caps), or
    None: the report's own probe goes through its workers, this one does not."""
    env = dict(os.environ, GALLIUM_DRIVER="softpipe")
    for prog in dict.fromkeys(r["sample"] for r in plan):
        exe = Path(bin_dir) / prog
        if not exe.is_file():
            continue
        try:
            p = subprocess.run([str(exe), "--backend", "egl", "--caps", "--json"], env=env,
                               capture_output=True, text=True, timeout=120,
                               stdin=subprocess.DEVNULL)
        except (OSError, subprocess.TimeoutExpired):
            return None
        for line in reversed(p.stdout.splitlines()):
            if line.startswith("{"):
                return json.loads(line).get("renderer")
        return None
    return None


def check_drivers(report_dir, plan, rows, softpipe_renderer):
    """Every ok row drawn by the driver it names; softpipe's runs, skips and plot series."""
    for r in rows:
        if r["status"] == "ok" and r["driver"] != "default" and \
                r["driver"].lower() not in r["renderer"].lower():
            fail(f"row {r['sample']} {r['driver']} {r['backend']} {r['settings']}: renderer "
                 f"{r['renderer']!r} is not driver {r['driver']}")
    soft = [r for r in rows if r["driver"] == "softpipe"]
    if not softpipe_renderer or "softpipe" not in softpipe_renderer.lower():
        if soft:
            fail("softpipe does not answer a direct probe, yet the report has softpipe rows")
        print(f"note: softpipe not available here (probe: {softpipe_renderer!r}); "
              "its series are not checked")
        return 0
    if not any(r["driver"] == "softpipe" for r in plan):
        fail("softpipe answers a probe run but the report planned no softpipe run")
    ok = [r for r in soft if r["status"] == "ok"]
    if not ok:
        fail("no softpipe run succeeded")
    if any(r["renderer"] != "softpipe" for r in ok):
        fail(f"a softpipe row reports renderer {ok[0]['renderer']!r}")
    page = (report_dir / "index.html").read_text(encoding="utf-8")
    for r in soft:
        if r["status"] == "skipped" and (not r["reason"] or html.escape(r["reason"]) not in page):
            fail(f"softpipe run {r['sample']} {r['settings']} skipped without its reason on the "
                 f"page: {r['reason']!r}")
    plots = json.loads((report_dir / "plots.json").read_text(encoding="utf-8"))
    mine = [p for p in plots if p["driver"] == "softpipe" and p["status"] == "ok" and p["series"]]
    if not mine:
        fail("plots.json has no softpipe plot with a series")
    fronts = [p for p in plots if p["driver"] is None and p["status"] == "ok"
              and any(s.startswith("softpipe on ") for s in p["series"])]
    if not fronts:
        fail("no scene's comparison plot has a softpipe series")
    return len(ok)


def check_driver_sweeps(report_py, work):
    """--drivers NAME:BACKEND@quick in a full report plans that driver's quick sweep on that
    backend only (what "auto" does for softpipe), the other driver's full sweep: two --plan
    calls, no runs."""
    def plan(*args):
        return json.loads(subprocess.run(
            [sys.executable, str(report_py), "--out", str(work), "--plan", *args],
            capture_output=True, text=True, check=True).stdout)
    key = lambda r: (r["sample"], r["backend"], r["scene"], r["settings"])
    mixed = plan("--drivers", "llvmpipe,softpipe:egl@quick")
    quick = plan("--quick", "--drivers", "softpipe:egl")
    full = plan("--drivers", "llvmpipe")
    got_soft = [key(r) for r in mixed if r["driver"] == "softpipe"]
    if got_soft != [key(r) for r in quick]:
        fail(f"softpipe:egl@quick planned {len(got_soft)} runs, not softpipe's quick sweep on "
             f"egl ({len(quick)} runs)")
    if [key(r) for r in mixed if r["driver"] == "llvmpipe"] != [key(r) for r in full]:
        fail("llvmpipe's runs beside softpipe:egl@quick are not its full sweep")


def check_page(chromium, report_dir, work):
    page = (report_dir / "index.html").read_text(encoding="utf-8")
    n_img = len(re.findall(r"<img\b", page))
    checked = report_dir / ".aa-img-check.html"  # beside index.html so relative paths resolve
    checked.write_text(page.replace("</body>", CHECK_SCRIPT + "</body>"), encoding="utf-8")
    profile = Path(tempfile.mkdtemp(prefix="chromium-profile-", dir=work))
    cmd = [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
           # Virtual time lets the load event fire before the DOM is dumped, however slow the
           # machine; 30 s of it is far beyond what local files need.
           f"--window-size={WINDOW_WIDTH},900", "--virtual-time-budget=30000", "--dump-dom",
           checked.as_uri()]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=180, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        fail("chromium did not finish within 180 s")
    finally:
        checked.unlink()
    m = re.search(r"AA_IMG_CHECK (\{.*?\}) END", p.stdout)
    if not m:
        tail = (p.stderr.strip().splitlines() or ["(no stderr)"])[-1]
        fail(f"chromium (exit {p.returncode}) did not run the page's check script: {tail}")
    result = json.loads(m.group(1))
    if result["total"] != n_img:
        fail(f"the page has {n_img} <img> tags but the browser saw {result['total']}")
    if result["broken"]:
        fail(f"image did not load in the browser: {result['broken'][0]} "
             f"({len(result['broken'])} of {result['total']} broken)")
    if result.get("cut"):
        fail(f"image row wider than a {result['width']} px window: {result['cut'][0]} ends "
             f"outside it ({len(result['cut'])} images cut)")
    if result.get("nolegend"):
        fail(f"heatmap without a drawn colour legend in the browser: {result['nolegend'][0]} "
             f"({len(result['nolegend'])} heatmaps)")
    return result["total"]


# ------------------------------------------------------------------------------------------------
# The page's shape: order, level tables, legends


def check_legend_constants(source):
    """The legend's copies of the heatmap's scale, noise floor and ramp (report_html.py) equal
    the C++ that draws the heatmaps (common/app/sample_app.h, common/image/compare.cpp)."""
    sys.path.insert(0, str(Path(source) / "scripts"))
    import report_html
    app = (Path(source) / "common" / "app" / "sample_app.h").read_text(encoding="utf-8")
    full = re.search(r"kDiffFullScale\s*=\s*([0-9.]+)", app)
    floor = re.search(r"kDiffNoiseFloor\s*=\s*([0-9.]+)\s*/\s*([0-9.]+)", app)
    src = (Path(source) / "common" / "image" / "compare.cpp").read_text(encoding="utf-8")
    ramp = src[src.index("glm::vec3 ramp(double t)"):]
    stops = [(float(t), tuple(float(c) for c in (r, g, b))) for t, r, g, b in re.findall(
        r"\{([0-9.]+), \{([0-9.]+)f, ([0-9.]+)f, ([0-9.]+)f\}\}", ramp[:ramp.index("return")])]
    start = re.search(r"noise_floor \? 0\.0 : ([0-9.]+) \+ ([0-9.]+) \* std::min", src)
    if not (full and floor and stops and start):
        fail("cannot find kDiffFullScale, kDiffNoiseFloor, ramp's stops or diff_heatmap's "
             "mapping in the C++ sources")
    if float(full.group(1)) != report_html.DIFF_FULL_SCALE:
        fail(f"legend full scale {report_html.DIFF_FULL_SCALE}, C++ {full.group(1)}")
    if abs(float(floor.group(1)) / float(floor.group(2)) - report_html.DIFF_NOISE_FLOOR) > 1e-12:
        fail(f"legend noise floor {report_html.DIFF_NOISE_FLOOR}, C++ {floor.group(1)}/"
             f"{floor.group(2)}")
    if stops != report_html.RAMP_STOPS:
        fail(f"legend ramp stops {report_html.RAMP_STOPS}, compare.cpp {stops}")
    if float(start.group(1)) != report_html.RAMP_START or \
            abs(float(start.group(2)) - (1 - report_html.RAMP_START)) > 1e-12:
        fail(f"legend ramp start {report_html.RAMP_START}, diff_heatmap {start.group(0)}")
    # The ticks sit where the ramp turns: errors 0, 0.069, 0.139, 0.208, 0.25 at full scale
    # 0.25 (stops 0.10, 0.35, 0.60, 0.85, 1.00 through t = 0.10 + 0.90 e / 0.25).
    ticks = [round(e, 3) for _, e in report_html.legend_ticks(0.25)]
    if ticks != [0.0, 0.069, 0.139, 0.208, 0.25]:
        fail(f"legend ticks {ticks}, expected the ramp's stops 0, 0.069, 0.139, 0.208, 0.25")
    print(f"legend: scale {full.group(1)}, floor {floor.group(1)}/{floor.group(2)}, "
          f"{len(stops)} ramp stops as in the C++")


def plottable(rec):
    """(frame_ms, edge RMSE) of an ok run with both, or None (the report's own rule, restated
    here so the tables are checked against an independent reading of results.json)."""
    r = rec.get("result") or {}
    ms = r.get("frame_ms")
    err = ((r.get("metrics") or {}).get("edge") or {}).get("rmse")
    if rec["status"] != "ok" or not isinstance(ms, (int, float)) or not isinstance(err, (int, float)):
        return None
    return (ms, err) if ms > 0 and err == err and abs(err) != float("inf") else None


def check_order(page, runs):
    """Plots, then the image rows (one per technique with a showcase run), then the tables."""
    marks = {k: page.find(f'<h2 id="{k}">') for k in ("plots", "images", "levels", "runs")}
    missing = [k for k, v in marks.items() if v < 0]
    if missing:
        fail(f"the page has no section id={missing[0]!r}")
    if not marks["plots"] < marks["images"] < marks["levels"] < marks["runs"]:
        fail(f"sections out of order (plots, images, levels, runs): {marks}")
    tables = [m.start() for m in re.finditer(r"<table\b", page)]
    if tables and tables[0] < marks["levels"]:
        fail("a table comes before the fastest-technique tables, ahead of the plots and images")
    # The speed-error plots are plot_<scene>_*.png (report_plots.write_plots); the studies'
    # plots come with their sections after the tables.
    late = [m.start() for m in re.finditer(r'<img class="plot" src="plot_|<div class="showcase">',
                                           page) if m.start() > marks["levels"]]
    if late:
        fail(f"a speed-error plot or image row comes after the tables (at {late[0]})")
    if not re.search(r'<img class="plot" src="plot_', page[:marks["images"]]):
        fail("no speed-error plot before the image rows")
    rows = page.count('<div class="showcase">')
    want = len({r["sample"] for r in runs if r["showcase"] and r["status"] == "ok"})
    if rows != want:
        fail(f"{rows} image rows, expected one per technique with a showcase run ({want})")
    return rows


def check_ref_bench(page, report_dir):
    """The ref_bench section: with pycairo, one table row per scene of ref_bench.json (the
    quick run: the 1k scene, painter and depth); without it, the skip and its reason."""
    start = page.find('<h2 id="ref_bench">')
    if start < 0:
        fail("the page has no section id='ref_bench'")
    section = page[start:page.find("<h2", start + 1)]
    try:
        import cairo  # noqa: F401
    except ImportError:
        if "python3-cairo is missing" not in section:
            fail("pycairo is missing but the ref_bench section does not say so")
        return 0
    try:
        rows = json.loads((report_dir / "ref_bench.json").read_text(encoding="utf-8"))["rows"]
    except (OSError, ValueError, KeyError) as e:
        fail(f"ref_bench.json unreadable: {e}")
    shown = section.count("<tr><td>")
    if not rows or shown != len(rows):
        fail(f"ref_bench: {shown} table rows for {len(rows)} rows in ref_bench.json")
    if any(not (r.get("refrast_ms", 0) > 0 and r.get("cairo_ms", 0) > 0) for r in rows):
        fail("ref_bench: a row without both times")
    return shown


def main_references(runs):
    """{scene: the reference most of its plottable runs are judged against (tie: exact-box,
    then by name)}, and {scene: {reference: count}}."""
    counts = {}
    for r in runs:
        if plottable(r):
            ref = r["result"].get("reference", "exact-box")
            counts.setdefault(r["scene"], {}).setdefault(ref, 0)
            counts[r["scene"]][ref] += 1
    return {sc: sorted(k, key=lambda x: (-k[x], x != "exact-box", x))[0]
            for sc, k in counts.items()}, counts


def check_levels(page, runs, thresholds):
    """Each level table: judged against its scene's main reference, named in its heading; a
    per-driver table's cells are the fastest run an independent pass finds; a motion scene
    (shutter reference) reaches at least one level."""
    by_index = {r["index"]: r for r in runs}
    refs, _ = main_references(runs)
    tables = re.findall(r'<h4>(.*?)</h4>\s*<table class="levels" data-scene="([^"]*)" '
                        r'data-group="([^"]*)" data-reference="([^"]*)">(.*?)</table>', page, re.S)
    if refs and not tables:
        fail("no fastest-technique table on the page")
    seen_scenes, reached = set(), {}
    for heading, scene, group, ref, body in tables:
        scene, group, ref = html.unescape(scene), html.unescape(group), html.unescape(ref)
        seen_scenes.add(scene)
        if ref != refs.get(scene):
            fail(f"scene {scene}'s table judges against {ref}; most of its runs use "
                 f"{refs.get(scene)}")
        if f"against {html.escape(ref)}" not in heading:
            fail(f"the heading of scene {scene}'s table does not name its reference {ref}: "
                 f"{heading!r}")
        rows = re.findall(r'<tr><td class="n">([0-9.e-]+)</td>(.*?)</tr>', body, re.S)
        if [float(t) for t, _ in rows] != thresholds:
            fail(f"scene {scene} table rows {[t for t, _ in rows]}, levels {thresholds}")
        for t, cells in rows:
            for idx in map(int, re.findall(r'href="#run(\d+)"', cells)):
                rec = by_index.get(idx)
                p = plottable(rec) if rec else None
                if not p or rec["scene"] != scene or rec["result"].get("reference") != ref \
                        or p[1] > float(t):
                    fail(f"scene {scene} level {t}: run #{idx} is not an ok run of the scene "
                         f"judged against {ref} within the level")
                reached.setdefault(scene, set()).add(float(t))
            if not group:
                continue
            cand = [r for r in runs if r["scene"] == scene and plottable(r)
                    and f"{r.get('driver') or 'default'} on {r['backend']}" == group
                    and r["result"].get("reference") == ref and plottable(r)[1] <= float(t)]
            best = min(cand, key=lambda r: (plottable(r)[0], r["index"]), default=None)
            got = re.findall(r'href="#run(\d+)"', cells)
            if (best is None) != (not got) or (best and int(got[0]) != best["index"]):
                fail(f"scene {scene} on {group} level {t}: the table has "
                     f"{'#' + got[0] if got else 'no run'}, the fastest within it is "
                     f"{'#' + str(best['index']) if best else 'none'}")
    missing = sorted(set(refs) - seen_scenes)
    if missing:
        fail(f"scene {missing[0]} has plottable runs but no fastest-technique table")
    motion = sorted(sc for sc, ref in refs.items() if ref.startswith("exact-shutter"))
    if not any(r["sample"] == "motion_blur" and plottable(r) for r in runs):
        print("note: no motion_blur run succeeded; the motion scenes' tables are not checked")
    elif not motion:
        fail("motion_blur's runs succeeded but no scene's tables use the shutter reference")
    for sc in motion:
        if not reached.get(sc):
            fail(f"motion scene {sc}: no run reaches any level against {refs[sc]}")
    return len(tables), {sc: min(reached[sc]) for sc in motion}


def check_legends(page, runs):
    """Every heatmap <img> of the page sits in a figure with a legend whose scale and floor are
    its run's (diff_scale, diff_noise_floor of the run's JSON)."""
    diffs = {r["images"]["diff"]: r for r in runs if r["status"] == "ok" and "diff" in r.get("images", {})}
    n = 0
    for fig in re.findall(r"<figure>(.*?)</figure>", page, re.S):
        m = re.search(r'<img [^>]*src="([^"]*\.diff\.png)"', fig)
        if not m:
            continue
        n += 1
        src = html.unescape(m.group(1))
        leg = re.search(r'class="legend" data-scale="([^"]+)" data-floor="([^"]+)"', fig)
        if not leg:
            fail(f"heatmap {src} has no legend in its figure")
        rec = diffs.get(src)
        if rec is None:
            fail(f"heatmap {src} is not a run's diff image")
        r = rec["result"]
        for key, got in (("diff_scale", leg.group(1)), ("diff_noise_floor", leg.group(2))):
            if key in r and abs(float(got) - r[key]) > 1e-6 * max(1.0, r[key]):
                fail(f"heatmap {src}: legend {key} {got}, the run used {r[key]}")
    if re.search(r'<img [^>]*src="[^"]*\.diff\.png"', page) and not n:
        fail("a heatmap <img> outside a figure (no legend can sit beside it)")
    return n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", default=str(Path(__file__).resolve().parent.parent))
    ap.add_argument("--keep", help="write the report here instead of a temporary folder")
    ap.add_argument("--drivers", default="auto", help="report.py --drivers (default auto)")
    a = ap.parse_args()

    check_legend_constants(a.source)
    chromium = find_chromium()
    if not chromium:
        skip("chromium not installed")
    report_py = Path(a.source) / "scripts" / "report.py"
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="aa-report-test-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        # --plan with --bin: "auto" probes for softpipe as the run will.
        plan = json.loads(subprocess.run(
            [sys.executable, str(report_py), "--bin", a.bin, "--out", str(work), "--quick",
             "--drivers", a.drivers, "--plan"],
            capture_output=True, text=True, check=True).stdout)
        check_driver_sweeps(report_py, work)
        softpipe = probe_softpipe(a.bin, plan)
        p = subprocess.run([sys.executable, str(report_py), "--bin", a.bin, "--out", str(work),
                            "--quick", "--drivers", a.drivers], text=True,
                           stdin=subprocess.DEVNULL)
        report_dir = work / "report"
        if p.returncode not in (0, 1) or not (report_dir / "index.html").is_file():
            fail(f"report.py exited {p.returncode} without writing index.html")
        rows = check_csv(report_dir, plan)
        if p.returncode != 0:
            fail("report.py reported errors (see its output above)")
        if not any(r["status"] == "ok" for r in rows):
            skip("no backend could run any sample (every run was skipped)")
        n_soft = check_drivers(report_dir, plan, rows, softpipe)
        saved = json.loads((report_dir / "results.json").read_text(encoding="utf-8"))
        page = (report_dir / "index.html").read_text(encoding="utf-8")
        n_rows = check_order(page, saved["runs"])
        n_tables, motion = check_levels(page, saved["runs"], saved["meta"]["thresholds"])
        n_legends = check_legends(page, saved["runs"])
        n_bench = check_ref_bench(page, report_dir)
        n = check_page(chromium, report_dir, work)
        print(f"PASS: {len(rows)} rows as planned ({n_soft} softpipe runs ok), {n} images "
              f"loaded in {chromium}; {n_rows} image rows before {n_tables} level tables; "
              f"motion scenes' tightest level reached: {motion}; {n_legends} heatmaps with "
              f"legends; {n_bench} ref_bench rows")
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
