"""The book's condition on texture brushes (10.5): "this method can work well if there isn't a
large disparity between the size of the texture map and the window-space size of the polygon".

Every run draws the `sizes` layout (four points at sub-pixel offsets and four lines at 0-80
degrees, all S pixels across) with a brush of T texels, whose shape is T/2 texels across: the
brush matches at S = T/2 (one texel per pixel), is minified below (S < T/2: several texels per
pixel) and magnified above. Measured per run, against render_composited of the exact coverage:
  edge   the edge RMSE (every pixel some primitive covers partially)
  sum    the worst relative error of one primitive's summed coverage (drawn alone)
Used by checks.py (asserting the page's claims) and scripts/figures.py (the page's tables).
"""

BRUSH_SIZES = [8, 16, 32, 64, 128, 256]
SCREEN_SIZES = [0.5, 1, 2, 4, 8, 16, 32, 64]
# (--texture-filter, --mipmaps, what the page calls it)
FILTERS = [
    ("nearest", "off", "nearest, no mipmaps"),
    ("linear", "off", "linear, no mipmaps"),
    ("linear", "on", "linear, nearest mipmap level"),
    ("trilinear", "on", "trilinear"),
]


def args(brush, screen, texture_filter, mipmaps):
    return ["--layout", "sizes", "--screen-size", f"{screen:g}", "--brush-size", str(brush),
            "--texture-filter", texture_filter, "--mipmaps", mipmaps, "--sums"]


def measure(run, brush, screen, texture_filter, mipmaps):
    """{'edge': ..., 'sum': ...} of one run, None when it was skipped. `run(args)` returns the
    sample's JSON (or None)."""
    r = run(args(brush, screen, texture_filter, mipmaps))
    if r is None or "skipped" in r:
        return None
    return {"edge": r["metrics"]["edge"]["rmse"], "sum": r["worst_sum_error"],
            "ms": r.get("frame_ms")}


def study(run, brushes=BRUSH_SIZES, screens=SCREEN_SIZES, filters=FILTERS):
    """{(filter, mipmaps): {(T, S): measure}} over the grid."""
    return {(f, m): {(t, s): measure(run, t, s, f, m) for t in brushes for s in screens}
            for f, m, _ in filters}


def table(results, texture_filter, mipmaps, what="edge"):
    """A markdown table: a row per brush size, a column per screen size, the matched cell in
    bold."""
    grid = results[(texture_filter, mipmaps)]
    brushes = sorted({t for t, _ in grid})
    screens = sorted({s for _, s in grid})
    out = ["| brush texels \\ screen px | " + " | ".join(f"{s:g}" for s in screens) + " |",
           "|---|" + "---|" * len(screens)]
    for t in brushes:
        cells = []
        for s in screens:
            m = grid[(t, s)]
            v = "skip" if m is None else f"{m[what]:.3f}"
            cells.append(f"**{v}**" if s == t / 2 else v)
        out.append(f"| {t} | " + " | ".join(cells) + " |")
    return out
