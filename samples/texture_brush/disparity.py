"""The book's condition on texture brushes (10.5): they work while the texture's size and the
window-space size of the primitive are not far apart.

Every run is texture_brush_study (PROGRAM: texture_brush with each primitive also drawn alone)
on the `sizes` layout (four points at sub-pixel offsets and four lines at 0-80
degrees, all S pixels across) with a brush of T texels, whose shape is T/2 texels across: the
brush matches at S = T/2 (one texel per pixel), is minified below (S < T/2: several texels per
pixel) and magnified above. Measured per run, against render_composited of the exact coverage:
  edge   the edge RMSE (every pixel some primitive covers partially)
  sum    the worst relative error of one primitive's summed coverage (drawn alone)
Used by checks.py (asserting the page's claims) and scripts/figures.py (the page's tables).
"""

PROGRAM = "texture_brush_study"
BRUSH_SIZES = [8, 16, 32, 64, 128, 256]
SCREEN_SIZES = [0.5, 1, 2, 4, 8, 16, 32, 64]
# (--texture-filter, --mipmaps, what the page calls it[, --supersample])
FILTERS = [
    ("nearest", "off", "nearest, no mipmaps"),
    ("linear", "off", "linear, no mipmaps"),
    ("linear", "on", "linear, nearest mipmap level"),
    ("trilinear", "on", "trilinear"),
    ("trilinear", "on", "trilinear, supersampled 2x", 2),
]


def supersample_of(f):
    return f[3] if len(f) > 3 else 1


def args(brush, screen, texture_filter, mipmaps, supersample=1):
    return ["--layout", "sizes", "--screen-size", f"{screen:g}", "--brush-size", str(brush),
            "--texture-filter", texture_filter, "--mipmaps", mipmaps] + \
        (["--supersample", str(supersample)] if supersample > 1 else [])


def measure(run, brush, screen, texture_filter, mipmaps, supersample=1):
    """{'edge': ..., 'sum': ...} of one run, None when it was skipped. `run(args)` runs PROGRAM
    and returns its JSON (or None)."""
    r = run(args(brush, screen, texture_filter, mipmaps, supersample))
    if r is None or "skipped" in r:
        return None
    return {"edge": r["metrics"]["edge"]["rmse"], "sum": r["worst_sum_error"],
            "ms": r.get("frame_ms")}


def study(run, brushes=BRUSH_SIZES, screens=SCREEN_SIZES, filters=FILTERS):
    """{(filter, mipmaps, supersample): {(T, S): measure}} over the grid."""
    return {(f[0], f[1], supersample_of(f)):
            {(t, s): measure(run, t, s, f[0], f[1], supersample_of(f))
             for t in brushes for s in screens} for f in filters}


def table(results, texture_filter, mipmaps, what="edge", supersample=1):
    """A markdown table: a row per brush size, a column per screen size, the matched cell
    (S = T / 2 / supersample) in bold."""
    grid = results[(texture_filter, mipmaps, supersample)]
    brushes = sorted({t for t, _ in grid})
    screens = sorted({s for _, s in grid})
    out = ["| brush texels \\ screen px | " + " | ".join(f"{s:g}" for s in screens) + " |",
           "|---|" + "---|" * len(screens)]
    for t in brushes:
        cells = []
        for s in screens:
            m = grid[(t, s)]
            v = "skip" if m is None else f"{m[what]:.3f}"
            cells.append(f"**{v}**" if s == t / 2 / supersample else v)
        out.append(f"| {t} | " + " | ".join(cells) + " |")
    return out
