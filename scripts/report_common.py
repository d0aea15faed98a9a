"""Constants and small helpers shared by the report's parts (scripts/report.py)."""

import math
import os
import tempfile
from pathlib import Path

SCRIPT_DIR = Path(__file__).resolve().parent
DEFAULT_SAMPLES_DIR = SCRIPT_DIR.parent / "samples"
# Edge-RMSE levels for the "fastest technique that reaches it" table. 0.1 is roughly what a
# 2-sample pattern leaves on a slanted edge, 0.005 is below one 8-bit step of RMSE (1/255 = 0.0039
# is the floor an RGBA8 result can reach), so the list spans "barely antialiased" to "converged".
DEFAULT_THRESHOLDS = [0.1, 0.05, 0.02, 0.01, 0.005]
# Log-log plots cannot show 0; an exact match is drawn at this floor (well below 1/255).
PLOT_ERROR_FLOOR = 1e-5
SWEEP_KEYS = {"program", "title", "description", "scenes", "axes", "fixed", "exclude", "include",
              "series", "repeat", "showcase", "quick", "comment"}
QUICK_KEYS = SWEEP_KEYS - {"program", "title", "description", "quick", "comment"}
IMAGE_FLAGS = {"out": "--out", "ref": "--ref-out", "diff": "--diff-out", "aliased": "--aliased-out"}



UMASK = os.umask(0)
os.umask(UMASK)


class BadSweep(Exception):
    """A sweep.json that cannot be used; the message is one line naming file and field."""


# ------------------------------------------------------------------------------------------------
# Small helpers


def write_atomically(path, data):
    """Writes bytes or text to `path` via a temporary in the same folder and os.replace, so a
    reader never sees half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8")
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o666 & ~UMASK)  # mkstemp makes 0600; give what open() would have
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def fmt_value(v):
    if isinstance(v, bool):
        return "on" if v else "off"
    return str(v)


def safe_name(text):
    return "".join(c if c.isalnum() or c in "-_.=" else "-" for c in text)


def num(x):
    """A finite float, or None (JSON null, inf, nan, missing)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def fmt_num(x, digits=5):
    x = num(x)
    if x is None:
        return ""
    return f"{x:.{digits}g}"


def driver_of(rec):
    """The Mesa driver (GALLIUM_DRIVER) a run or perf entry asked for; "default" for records of
    reports written before --drivers (their runs got the caller's environment)."""
    return rec.get("driver") or "default"


def dig(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d
