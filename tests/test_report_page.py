#!/usr/bin/env python3
"""End-to-end test of scripts/report.py: runs the quick sweep into a temporary folder, checks
that results.csv has exactly one row per planned run and no errors, then opens index.html in
headless Chromium and checks that every <img> loaded (naturalWidth > 0).

The drivers: the report runs every sweep per Mesa driver (--drivers, default auto: llvmpipe,
plus softpipe on egl where a probe gets it). Every row names its driver, and a row's renderer
must be that driver's. When softpipe answers a probe made here directly (not through the
report's servers), the plan must have softpipe runs, one at least must succeed with renderer
"softpipe", its skipped runs must carry their reason onto the page, and the plots must have
a softpipe plot and a softpipe series in a scene's comparison of fronts. And --plan checks
that NAME:BACKEND@quick gives that driver the quick sweep in a full report (auto's softpipe).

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
  out.textContent = 'AA_IMG_CHECK ' + JSON.stringify({total: imgs.length, broken: bad, cut: cut,
                                                      width: width}) + ' END';
  document.body.appendChild(out);
});
</script>
"""

# The narrowest window the report is laid out for (issue 17: its image rows overflowed 1400 px).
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
    None: the report's own probe goes through its servers, this one does not."""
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
    return result["total"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", default=str(Path(__file__).resolve().parent.parent))
    ap.add_argument("--keep", help="write the report here instead of a temporary folder")
    ap.add_argument("--drivers", default="auto", help="report.py --drivers (default auto)")
    a = ap.parse_args()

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
        n = check_page(chromium, report_dir, work)
        print(f"PASS: {len(rows)} rows as planned ({n_soft} softpipe runs ok), {n} images "
              f"loaded in {chromium}")
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
