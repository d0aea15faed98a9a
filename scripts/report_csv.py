"""results.csv: one row per run."""

import csv
import io

from report_common import dig, driver_of, fmt_num, num, write_atomically

# ------------------------------------------------------------------------------------------------
# results.csv

CSV_COLUMNS = [
    "technique", "sample", "driver", "backend", "renderer", "scene", "settings", "samples",
    "frame_ms", "frame_ms_min", "frame_ms_max",
    "rmse_all", "max_abs_all", "psnr_all", "rmse_edge", "max_abs_edge", "psnr_edge",
    "reference", "prediction_pass", "prediction_fraction_within", "prediction_max_abs",
    "status", "reason", "image",
]


def csv_row(rec):
    r = rec.get("result") or {}
    times = [t for t in (num(x) for x in r.get("frame_ms_all", []) or []) if t is not None]
    pred = r.get("prediction") if isinstance(r.get("prediction"), dict) else None
    m = lambda part, key: fmt_num(dig(r, "metrics", part, key), 6)
    return {
        "technique": r.get("technique", rec["sample"]),
        "sample": rec["sample"],
        "driver": driver_of(rec),
        "backend": rec["backend"],
        "renderer": r.get("renderer", ""),
        "scene": rec["scene"],
        "settings": rec["settings"],
        "samples": r.get("samples", ""),
        "frame_ms": fmt_num(r.get("frame_ms"), 6),
        "frame_ms_min": fmt_num(min(times), 6) if times else "",
        "frame_ms_max": fmt_num(max(times), 6) if times else "",
        "rmse_all": m("all", "rmse"), "max_abs_all": m("all", "max_abs"), "psnr_all": m("all", "psnr"),
        "rmse_edge": m("edge", "rmse"), "max_abs_edge": m("edge", "max_abs"),
        "psnr_edge": m("edge", "psnr"),
        "reference": r.get("reference", ""),
        "prediction_pass": "" if pred is None else ("yes" if pred.get("pass") else "no"),
        "prediction_fraction_within": "" if pred is None else fmt_num(pred.get("fraction_within"), 6),
        "prediction_max_abs": "" if pred is None else fmt_num(pred.get("max_abs"), 6),
        "status": rec["status"],
        "reason": rec["reason"],
        "image": rec.get("images", {}).get("out", ""),
    }


def write_csv(path, records):
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    for rec in records:
        w.writerow(csv_row(rec))
    write_atomically(path, buf.getvalue())
