"""The exact reference's speed against cairo (scripts/ref_bench.py), run into the report folder
and read back as a page section."""

import json
import sys
from pathlib import Path

from report_common import fmt_num
from report_html import esc, td_num
from report_running import run_tool, tool_progress

BENCH = Path(__file__).resolve().parent / "ref_bench.py"
FILE = "ref_bench.json"
# Full: 1k/10k/100k triangles at 1024^2, painter and depth, 1 and 2 threads, medians of 3
# (about a minute on the 2-core build machine); 1M and 4096^2 are ref_bench.py --full, which
# takes several minutes. --quick: the 1k scene once, enough for the page test to see the table.
FULL_ARGS = ["--repeat", "3"]
QUICK_ARGS = ["--sizes", "1000", "--repeat", "1"]
# The goals the table is read against, as the project set them for the exact reference (the
# README's "The exact reference's speed"): within 1.5x of cairo per core from 10k triangles up
# (painter's order), a depth-tested scene within 2x of its painter twin, and 2 threads at least
# 1.8x one (also perf_targets' c.scaling goal, tools/perf_targets/main.cpp).
RATIO_GOAL, RATIO_FROM, DEPTH_GOAL, THREADS_GOAL = 1.5, 10000, 2.0, 1.8


def run_ref_bench(bin_dir, report_dir, quick, timeout):
    """ref_bench.py into report_dir/ref_bench.json; returns {status, reason, wall_s, args}."""
    args = QUICK_ARGS if quick else FULL_ARGS
    r = run_tool([sys.executable, str(BENCH), "--bin", str(bin_dir),
                  "--json", str(Path(report_dir) / FILE), *args],
                 [Path(report_dir) / FILE], timeout)
    entry = {"status": r["status"], "reason": r["reason"], "wall_s": r["wall_s"], "args": args}
    tool_progress("[bench] ref_bench", entry)
    return entry


def verdict(value, goal, at_most=True):
    if value is None or goal is None:
        return ""
    ok = value <= goal if at_most else value >= goal
    return '<span class="pass">met</span>' if ok else '<span class="fail">not met</span>'


def html_ref_bench(report_dir, entry):
    if entry is None:
        return "<p>ref_bench was not run for this report.</p>"
    if entry.get("status") != "ok":
        return f"<p>ref_bench: {esc(entry.get('status'))}: {esc(entry.get('reason'))}</p>"
    try:
        data = json.loads((Path(report_dir) / FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        return f"<p>ref_bench: cannot read {FILE}: {esc(e)}</p>"
    meta = data.get("meta", {})
    load = ", ".join(fmt_num(x, 2) for x in meta.get("load_average", []))
    repeat = meta.get("repeat", 0)
    runs = f"the median of {repeat} runs" if repeat != 1 else "from one run"
    parts = [
        "<p><code>refrast --mode exact</code> (its own <code>ms</code>: window transform and "
        "render, not parsing or encoding) against cairo (pixman's rasterizer, "
        f"cairo {esc(meta.get('cairo', '?'))}, one core, the paint loop only) on the same random "
        f"triangles of shrinking size, runs interleaved; each figure {esc(runs)}. cairo composites each path's coverage alone "
        "(shared edges conflate), so it is not exact; the reference is. ratio = refrast (one "
        "thread) / cairo, the issue's measure: a fresh refrast process, whose time includes "
        "making its image, against a loop drawing into a surface made beforehand; the two "
        "like-for-like ratios: warm = refrast's third render in one <code>--batch</code> "
        "worker (its memory faulted in, as in the suite's own workers) / cairo, and cold = "
        "refrast / cairo with the surface made inside the clock; depth/painter = a depth-tested scene over its painter twin; "
        "2 threads = one thread's time over two threads'. ns per part = refrast's time per "
        "visible part it computed (each worked pixel's primitives and background): flat where "
        "the cost is linear in that work. noise = (max - min) / median of the "
        f"runs: distrust rows where it is large. Load average at the end: {esc(load)}; "
        f"{esc(meta.get('cpus', '?'))} CPUs. Goals: ratio at most {RATIO_GOAL} from "
        f"{RATIO_FROM:,} triangles up (painter), depth/painter at most {DEPTH_GOAL}, 2 threads "
        f'at least {THREADS_GOAL}. (<a href="{FILE}">json</a>; more sizes: '
        "<code>scripts/ref_bench.py --full</code>)</p>",
        "<table><tr><th>triangles</th><th>window</th><th>order</th><th>refrast ms</th>"
        "<th>cairo ms</th><th>ratio</th><th></th><th>warm ms</th><th>warm ratio</th>"
        "<th></th><th>cold ratio</th><th></th><th>depth/painter</th><th></th>"
        "<th>2 threads</th><th></th><th>edge pixels</th><th>ns per edge pixel</th>"
        "<th>ns per part</th>"
        "<th>noise</th></tr>",
    ]
    for row in data.get("rows", []):
        ratio_goal = RATIO_GOAL if row["order"] == "painter" and row["size"] >= RATIO_FROM else None
        dp = row.get("depth_over_painter")
        ts = row.get("thread_scaling")
        parts.append(
            f"<tr><td>{row['size']:,}</td><td>{row['window']}</td><td>{esc(row['order'])}</td>"
            f"{td_num(row['refrast_ms'])}{td_num(row['cairo_ms'])}{td_num(row['ratio'], 3)}"
            f"<td>{verdict(row['ratio'], ratio_goal)}</td>{td_num(row.get('refrast_warm_ms'))}"
            f"{td_num(row.get('warm_ratio'), 3)}<td>{verdict(row.get('warm_ratio'), ratio_goal)}</td>"
            f"{td_num(row.get('cold_ratio'), 3)}<td>{verdict(row.get('cold_ratio'), ratio_goal)}</td>"
            f"{td_num(dp, 3)}"
            f"<td>{verdict(dp, DEPTH_GOAL)}</td>{td_num(ts, 3)}"
            f"<td>{verdict(ts, THREADS_GOAL, at_most=False)}</td>"
            f"<td class=\"n\">{esc(format(row['edge_pixels'], ',') if row.get('edge_pixels') else '')}</td>"
            f"{td_num(row.get('ns_per_edge_pixel'), 3)}{td_num(row.get('ns_per_part'), 3)}"
            f"{td_num(row.get('noise'), 2)}</tr>")
    parts.append("</table>")
    return "\n".join(parts)
