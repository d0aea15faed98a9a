// The exact visible-area engine (see coverage.h).
//
// Per pixel, in pixel-local coordinates (the pixel is the unit square), each convex
// primitive's horizontal cross-section at height y is an interval [L(y), R(y)] whose ends are
// straight lines (polygon edges) or circle arcs (discs). The pixel is cut into horizontal slabs
// at every "critical" y: the pixel's bottom and top, the ends of every boundary piece, and
// every y where two boundaries may cross (both roots of line-circle and circle-circle
// equations, unchecked: an extra cut is harmless). Inside a slab no two boundaries cross, so
// their left-to-right order is the order at the slab's mid-height. Sweeping that order from
// left to right, the primitives whose interval contains a cell are known, hence the cell's
// winner; the cell's exact area (or weighted integral) is that of the region between its two
// bounding curves over the slab: a trapezoid (midpoint rule is exact) or a region under an arc
// (closed-form antiderivative of sqrt(r^2 - t^2)).
//
// Depth test: with the lines where two primitives' depth planes are equal added as boundaries
// (and their crossings as critical ys), no cell contains a point where the depth order of two
// covering primitives changes, so the winner at the cell's mid-point is the winner in the whole
// cell and the result stays exact for interpenetrating planar primitives.
#include "reference/coverage.h"

#include "core/parallel.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <numbers>
#include <numeric>
#include <utility>

namespace aa::ref::detail {
namespace {

using Curve = Piece::Curve;
using Role = Piece::Role;

// Crossings within this distance outside the pixel, or x-ranges this close, still count:
// extra critical ys cost time only, a missed one would cost accuracy.
constexpr double kMargin = 1e-9;

// few_polygons: visible areas below this are the rounding of its inclusion-exclusion sums.
constexpr double kRoundingNoise = 1e-14;

// The vertex after k of a polygon of n (a modulo by a variable is an integer division, the
// dearest step of these short loops).
inline std::size_t next_vertex(std::size_t k, std::size_t n) { return k + 1 < n ? k + 1 : 0; }

// integral of sqrt(r^2 - t^2) dt from 0 to t.
double arc_antiderivative(double r, double t) {
    t = std::clamp(t, -r, r);
    return 0.5 * (t * disc_half_width(r, t) + r * r * std::asin(std::clamp(t / r, -1.0, 1.0)));
}

void push_if_inside(std::vector<double>& ys, double y, double lo, double hi) {
    if (y > lo && y < hi) ys.push_back(y);
}

void line_line(const Piece& a, const Piece& b, double lo, double hi, std::vector<double>& ys) {
    const double ds = a.slope - b.slope;
    if (ds == 0) return;
    const double ym = 0.5 * (lo + hi);
    push_if_inside(ys, ym + (b.at(ym) - a.at(ym)) / ds, lo, hi);
}

// Line x = at(y) against the full circle of arc c: both intersection ys.
void line_circle(const Piece& line, const Piece& c, double lo, double hi, std::vector<double>& ys) {
    const double ym = 0.5 * (lo + hi);
    const glm::dvec2 p(line.at(ym), ym);
    const double n = std::hypot(line.slope, 1.0);
    const glm::dvec2 d(line.slope / n, 1.0 / n);
    const glm::dvec2 centre(c.cx, c.cy);
    const glm::dvec2 foot = p + glm::dot(centre - p, d) * d;
    const glm::dvec2 off = centre - foot;
    const double h2 = c.r * c.r - glm::dot(off, off);
    if (h2 < 0) return;
    const double h = std::sqrt(h2);
    push_if_inside(ys, foot.y - h * d.y, lo, hi);
    push_if_inside(ys, foot.y + h * d.y, lo, hi);
}

void circle_circle(const Piece& a, const Piece& b, double lo, double hi, std::vector<double>& ys) {
    const glm::dvec2 ca(a.cx, a.cy), cb(b.cx, b.cy);
    const glm::dvec2 d = cb - ca;
    const double dist = glm::length(d);
    if (dist == 0 || dist > a.r + b.r || dist < std::abs(a.r - b.r)) return;
    const double along = (a.r * a.r - b.r * b.r + dist * dist) / (2 * dist);
    const double h = disc_half_width(a.r, along);
    const glm::dvec2 mid = ca + d * (along / dist);
    push_if_inside(ys, mid.y - h * d.x / dist, lo, hi);
    push_if_inside(ys, mid.y + h * d.x / dist, lo, hi);
}

// Every y in (lo, hi) where pieces a and b may cross inside the pixel.
void crossings(const Piece& a, const Piece& b, std::vector<double>& ys) {
    // A convex shape's own boundaries meet only at piece ends.
    if (a.owner >= 0 && a.owner == b.owner) return;
    const double lo = std::max(a.ylo, b.ylo), hi = std::min(a.yhi, b.yhi);
    if (!(hi > lo)) return;
    const double xlo = std::max(a.xlo, b.xlo), xhi = std::min(a.xhi, b.xhi);
    if (xlo > xhi + kMargin) return;                 // x-ranges disjoint
    if (xhi < -kMargin || xlo > 1 + kMargin) return; // any crossing is outside the pixel
    const bool a_line = a.curve == Curve::Line, b_line = b.curve == Curve::Line;
    if (a_line && b_line)
        line_line(a, b, lo, hi, ys);
    else if (a_line)
        line_circle(a, b, lo, hi, ys);
    else if (b_line)
        line_circle(b, a, lo, hi, ys);
    else
        circle_circle(a, b, lo, hi, ys);
}

Piece vertical_line(double x, Role role) {
    Piece p;
    p.role = role;
    p.x0 = p.xlo = p.xhi = x;
    return p;
}

// The area integral of a piece over the slab [ya, yb]: integral of x(y) dy.
double area_integral(const Piece& pc, double x_mid, double ya, double yb) {
    const double h = yb - ya;
    if (pc.curve == Curve::Line) return h * x_mid; // midpoint rule: exact for a line
    const double s = arc_antiderivative(pc.r, yb - pc.cy) - arc_antiderivative(pc.r, ya - pc.cy);
    return pc.curve == Curve::ArcLeft ? pc.cx * h - s : pc.cx * h + s;
}

// The y-profile weights at a slab's Gauss nodes: the same for every straight piece in it.
void slab_y_weights(double ya, double yb, const WeightSet& w, PixelScratch& ps) {
    const std::size_t ny = w.dy.size();
    ps.slab_gy.resize(w.nodes.size() * ny);
    for (std::size_t q = 0; q < w.nodes.size(); ++q) {
        const double y = 0.5 * (ya + yb) + 0.5 * (yb - ya) * w.nodes[q];
        for (std::size_t iy = 0; iy < ny; ++iy)
            ps.slab_gy[q * ny + iy] = w.profile.value(w.dy[iy] + y - 0.5);
    }
}

// The weighted integrals of a piece over the slab [ya, yb]: for each weight (ix, iy),
// integral of gy(y) * Gx(x(y)) dy with Gx the antiderivative of the x-profile. Gauss-Legendre
// in y for lines; for arcs in the angle (y = cy + r sin t), which removes the square-root
// singularity at the top and bottom of the circle.
void weighted_integrals(const Piece& pc, double ya, double yb, const WeightSet& w, PixelScratch& ps,
                        std::vector<double>& out) {
    const int nx = int(w.dx.size()), ny = int(w.dy.size());
    out.assign(std::size_t(nx * ny), 0.0);
    ps.gx.resize(nx);
    ps.gy.resize(ny);
    const bool vertical = pc.curve == Curve::Line && pc.slope == 0; // sides, kinks: Gx fixed
    if (vertical)
        for (int ix = 0; ix < nx; ++ix)
            ps.gx[ix] = w.profile.integral(w.dx[ix] + pc.x0 - 0.5);
    double ta = 0, tb = 0;
    if (pc.curve != Curve::Line) {
        ta = std::asin(std::clamp((ya - pc.cy) / pc.r, -1.0, 1.0));
        tb = std::asin(std::clamp((yb - pc.cy) / pc.r, -1.0, 1.0));
    }
    for (std::size_t q = 0; q < w.nodes.size(); ++q) {
        double x, y, weight;
        const double* gy = &ps.slab_gy[q * ny];
        if (pc.curve == Curve::Line) {
            y = 0.5 * (ya + yb) + 0.5 * (yb - ya) * w.nodes[q];
            x = pc.at(y);
            weight = 0.5 * (yb - ya) * w.node_weights[q];
        } else {
            const double t = 0.5 * (ta + tb) + 0.5 * (tb - ta) * w.nodes[q];
            y = pc.cy + pc.r * std::sin(t);
            const double half = pc.r * std::cos(t);
            x = pc.curve == Curve::ArcLeft ? pc.cx - half : pc.cx + half;
            weight = 0.5 * (tb - ta) * w.node_weights[q] * half; // dy = r cos t dt
            for (int iy = 0; iy < ny; ++iy)
                ps.gy[iy] = w.profile.value(w.dy[iy] + y - 0.5);
            gy = ps.gy.data();
        }
        if (!vertical)
            for (int ix = 0; ix < nx; ++ix)
                ps.gx[ix] = w.profile.integral(w.dx[ix] + x - 0.5);
        for (int ix = 0; ix < nx; ++ix)
            for (int iy = 0; iy < ny; ++iy)
                out[ix * ny + iy] += weight * ps.gx[ix] * gy[iy];
    }
}

// integral over t in [0, h] of clamp(x0 + slope t, 0, 1): the line is split where it crosses
// x = 0 and x = 1, and each linear piece integrated by the midpoint rule (exact).
double clamped_line_integral(double x0, double slope, double h) {
    const double x1 = x0 + slope * h;
    if (x0 <= 0 && x1 <= 0) return 0; // left of the pixel all along
    if (x0 >= 1 && x1 >= 1) return h; // right of it
    double cuts[4] = {0.0, h, 0.0, 0.0};
    int n = 2;
    if (slope != 0)
        for (double x : {0.0, 1.0}) {
            // Only a line with its ends on either side crosses x inside (0, h): a division
            // saved for the others (an end within rounding of x would add a cut of ~1e-16).
            if ((x0 < x) == (x1 < x)) continue;
            const double t = (x - x0) / slope;
            if (t > 0 && t < h) cuts[n++] = t;
        }
    for (int k = 2; k < n; ++k) // insertion sort of at most four
        for (int m = k; m > 0 && cuts[m] < cuts[m - 1]; --m)
            std::swap(cuts[m], cuts[m - 1]);
    double sum = 0;
    for (int k = 0; k + 1 < n; ++k) {
        const double mid = 0.5 * (cuts[k] + cuts[k + 1]);
        sum += (cuts[k + 1] - cuts[k]) * std::clamp(x0 + slope * mid, 0.0, 1.0);
    }
    return sum;
}

// ---- Few polygons: exact areas by convex clipping (Coverage::few_polygons) -----------------

// Sutherland-Hodgman against an axis-aligned side of the pixel: keeps the part of `in` with
// sign * (v[axis] - value) >= 0. New vertices get v[axis] = value exactly.
void clip_axis(const std::vector<glm::dvec2>& in, int axis, double value, double sign,
               std::vector<glm::dvec2>& out) {
    out.clear();
    const std::size_t n = in.size();
    for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec2& a = in[k];
        const glm::dvec2& b = in[next_vertex(k, n)];
        const double da = sign * (a[axis] - value), db = sign * (b[axis] - value);
        if (da >= 0) out.push_back(a);
        if ((da >= 0) != (db >= 0)) {
            glm::dvec2 x = a + (b - a) * (da / (da - db));
            x[axis] = value;
            out.push_back(x);
        }
    }
}

// ... against the half-plane left of the directed line p -> q (a counter-clockwise edge's
// inside).
void clip_left_of(const std::vector<glm::dvec2>& in, glm::dvec2 p, glm::dvec2 q,
                  std::vector<glm::dvec2>& out) {
    out.clear();
    const glm::dvec2 d = q - p;
    const std::size_t n = in.size();
    auto side = [&](const glm::dvec2& v) { return d.x * (v.y - p.y) - d.y * (v.x - p.x); };
    for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec2& a = in[k];
        const glm::dvec2& b = in[next_vertex(k, n)];
        const double da = side(a), db = side(b);
        if (da >= 0) out.push_back(a);
        if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
    }
}

// Both sides of the directed line p -> q at once: `left` as clip_left_of, `right` the part
// with side <= 0. One side value per vertex, so the cut vertices of the two are the same.
void split_by_line(const std::vector<glm::dvec2>& in, glm::dvec2 p, glm::dvec2 q,
                   std::vector<glm::dvec2>& left, std::vector<glm::dvec2>& right) {
    left.clear();
    right.clear();
    const glm::dvec2 d = q - p;
    const std::size_t n = in.size();
    auto side = [&](const glm::dvec2& v) { return d.x * (v.y - p.y) - d.y * (v.x - p.x); };
    double db = side(in[0]);
    for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec2& a = in[k];
        const glm::dvec2& b = in[next_vertex(k, n)];
        const double da = db;
        db = k + 1 < n ? side(b) : side(in[0]);
        if (da >= 0) left.push_back(a);
        if (da <= 0) right.push_back(a);
        if ((da > 0 && db < 0) || (da < 0 && db > 0)) {
            const glm::dvec2 x = a + (b - a) * (da / (da - db));
            left.push_back(x);
            right.push_back(x);
        }
    }
}

double shoelace(const std::vector<glm::dvec2>& poly) {
    double twice = 0;
    const std::size_t n = poly.size();
    for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec2& a = poly[k];
        const glm::dvec2& b = poly[next_vertex(k, n)];
        twice += a.x * b.y - a.y * b.x;
    }
    return 0.5 * twice;
}

} // namespace

// ---- Weights ---------------------------------------------------------------------------------

void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
    nodes.assign(n, 0.0);
    weights.assign(n, 0.0);
    for (int k = 0; k < n; ++k) {
        double x = std::cos(std::numbers::pi * (k + 0.75) / (n + 0.5));
        double dp = 1;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1, p1 = x;
            for (int m = 2; m <= n; ++m) {
                const double p2 = ((2 * m - 1) * x * p1 - (m - 1) * p0) / m;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (x * p1 - p0) / (x * x - 1);
            const double dx = p1 / dp;
            x -= dx;
            if (std::abs(dx) < 1e-16) break;
        }
        nodes[k] = x;
        weights[k] = 2 / ((1 - x * x) * dp * dp);
    }
}

WeightSet::WeightSet(const Filter& f, std::vector<int> dx_, std::vector<int> dy_,
                     int quadrature_points)
    : profile(f), dx(std::move(dx_)), dy(std::move(dy_)) {
    gauss_legendre(quadrature_points, nodes, node_weights);
    // The profile eval1(d) has kinks at d = 0 (tent), d = +-radius (all): in local coordinates
    // u = 0.5 - dx + d.
    auto kinks = [&](const std::vector<int>& offsets, std::vector<double>& out) {
        for (int o : offsets)
            for (double d : {-f.radius, 0.0, f.radius}) {
                const double u = 0.5 - o + d;
                if (u > 0 && u < 1) out.push_back(u);
            }
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
    };
    kinks(dx, kinks_u);
    kinks(dy, kinks_v);
    for (int ix : dx)
        for (int iy : dy)
            full.push_back((profile.integral(ix + 0.5) - profile.integral(ix - 0.5)) *
                           (profile.integral(iy + 0.5) - profile.integral(iy - 0.5)));
}

// ---- Preparation and row classification -----------------------------------------------------

namespace {

// Calls f(edge) for each edge of polygon `poly` that is not horizontal (a horizontal edge's
// ends are its neighbours' ends), in the polygon's order; with a window [y0, y1], only for
// those overlapping it (min(top, y1) > max(bottom, y0)), tested before the slope's division.
template <class EdgeT, class F>
void for_each_edge(std::span<const glm::dvec2> poly, F&& f, double y0 = -INFINITY,
                   double y1 = INFINITY) {
    for (std::size_t k = 0; k < poly.size(); ++k) {
        const glm::dvec2& a = poly[k];
        const glm::dvec2& b = poly[next_vertex(k, poly.size())];
        if (a.y == b.y) continue;
        const glm::dvec2& low = a.y < b.y ? a : b;
        const glm::dvec2& high = a.y < b.y ? b : a;
        if (!(std::min(high.y, y1) > std::max(low.y, y0))) continue;
        f(EdgeT{low.y, high.y, low.x, (high.x - low.x) / (high.y - low.y), b.y < a.y});
    }
}

} // namespace

void Coverage::edges_of(const WindowPrimitive& w, std::vector<Edge>& out) {
    out.clear();
    for_each_edge<Edge>(w.polygon, [&](const Edge& e) { out.push_back(e); });
}

Coverage::Coverage(const WindowScene& scene, int col0, int col1, int row0, int row1, int threads)
    : scene_(scene), col0_(col0), col1_(col1), row0_(row0), row1_(row1) {
    const std::size_t n = scene.primitives.size();
    // Per primitive work in chunks on `threads` threads: at 1M triangles the row entries are
    // 50 MB, and first touching them (page faults, core/huge_pages.h) is a large part of a
    // render. They are not zero-filled first (HugePageAllocator default-initializes trivial
    // types): each is written once, by the chunk that owns it, so those faults are taken in
    // parallel too. Apart from a depth-tested scene's planes (filled serially by DepthPlane's
    // initializers, then in chunks) and the tall primitives' records, nothing else is kept per
    // primitive: a short one's bounds and rows are recomputed from its vertices where needed
    // (at 1M, arrays of them would be 40 MB of fresh memory, to save a few min/max over
    // vertices at hand). Both passes take the rows from the same row_range of the same
    // primitive, so pass 2 fills exactly the slots pass 1 counted. Chunks are in primitive
    // order, so each row's entries come out ascending whatever the chunk count. 8 chunks a thread balance them (up to 64); one thread, or
    // under kOneChunkBelow primitives (~0.3 ms of preparation at the ~80 ns a primitive
    // measured at 1M), makes one: each chunk has a row-count array of its own, and 64 of
    // them for 1024 rows are 0.5 MB of fresh pages, 1.3 ms of a 10k render.
    const int workers = threads > 0 ? threads : default_thread_count();
    const int chunks = n < kOneChunkBelow || workers == 1 ? 1 : std::min(64, 8 * workers);
    auto chunked = [&](auto&& body) { // body(c, p) for every primitive p of chunk c
        parallel_for(
            chunks,
            [&](int c) {
                const std::size_t p1 = n * std::size_t(c + 1) / chunks;
                for (std::size_t p = n * std::size_t(c) / chunks; p < p1; ++p)
                    body(c, p);
            },
            chunks == 1 ? 1 : workers);
    };
    const int rows = std::max(0, row1 - row0);
    // The rows (relative to row0) a primitive's bounds touch; first > second when none.
    struct RowRange {
        int first, second;
    };
    auto row_range = [&](std::size_t p) {
        const WindowPrimitive& w = scene.primitives[p];
        const Bounds b = bounds_of(w);
        // Zero area covers nothing (degenerate triangles are kept in the scene harmlessly).
        const bool empty = w.shape == WindowPrimitive::Shape::Disc ? !(w.radius > 0)
                                                                   : !(signed_area(w.polygon) > 0);
        if (empty || !(b.xmax > col0) || !(b.xmin < col1) || !(b.ymax > row0) || !(b.ymin < row1))
            return RowRange{1, 0};
        return RowRange{clamp_index(std::floor(b.ymin), row0, row1 - 1) - row0,
                         clamp_index(std::ceil(b.ymax) - 1, row0, row1 - 1) - row0};
    };
    auto is_short = [](RowRange r) {
        return r.first <= r.second && r.second - r.first < kShortRows;
    };
    auto is_tall = [](RowRange r) { return r.second - r.first >= kShortRows; };

    // Pass 1: depth planes and, per chunk, a difference array of its short primitives' rows
    // (+1 at the first row, -1 after the last) and its list of tall ones.
    if (scene.depth_test) planes_.resize(n);
    const std::size_t stride = std::size_t(rows) + 1;
    std::vector<std::int64_t> at(std::size_t(chunks) * stride, 0);
    std::vector<std::vector<std::pair<int, RowRange>>> talls(static_cast<std::size_t>(chunks));
    chunked([&](int c, std::size_t p) {
        if (scene.depth_test) planes_[p] = scene.primitives[p].depth;
        const RowRange r = row_range(p);
        if (is_short(r)) {
            ++at[std::size_t(c) * stride + std::size_t(r.first)];
            --at[std::size_t(c) * stride + std::size_t(r.second) + 1];
        } else if (is_tall(r)) {
            talls[std::size_t(c)].emplace_back(int(p), r);
        }
    });
    // Entries per chunk and row, then where each chunk's entries of each row start: rows in
    // order, chunks in order within a row (serial: chunks x rows additions).
    for (int c = 0; c < chunks; ++c)
        for (std::size_t r = 1; r < stride; ++r)
            at[std::size_t(c) * stride + r] += at[std::size_t(c) * stride + r - 1];
    row_start_.assign(stride, 0);
    std::size_t total = 0;
    for (std::size_t r = 0; r + 1 < stride; ++r) {
        row_start_[r] = total;
        for (int c = 0; c < chunks; ++c)
            total +=
                std::size_t(std::exchange(at[std::size_t(c) * stride + r], std::int64_t(total)));
    }
    row_start_[stride - 1] = total;

    // Pass 2: each short primitive's span in each of its rows (empty where it touches none).
    row_entries_.resize(total);
    chunked([&](int c, std::size_t p) {
        const RowRange range = row_range(p);
        if (!is_short(range)) return;
        thread_local std::vector<Edge> edges;
        const WindowPrimitive& w = scene.primitives[p];
        edges_of(w, edges);
        const Bounds b = bounds_of(w);
        for (int r = range.first; r <= range.second; ++r) {
            RowSpan s;
            if (!row_span(w, b, edges, row0 + r, s)) s = {col0 + 1, col0, col0 + 1, col0};
            row_entries_[std::size_t(at[std::size_t(c) * stride + std::size_t(r)]++)] = {int(p), s};
        }
    });

    // Tall primitives: their records (in chunks, each from its own offset), then their list
    // per band, counted first and placed so that it is one array (serial, over the tall ones
    // only). Chunks in order keep talls_ and each band ascending.
    std::vector<std::size_t> tall_from(static_cast<std::size_t>(chunks) + 1, 0);
    for (int c = 0; c < chunks; ++c)
        tall_from[std::size_t(c) + 1] = tall_from[std::size_t(c)] + talls[std::size_t(c)].size();
    talls_.resize(tall_from.back());
    parallel_for(
        chunks,
        [&](int c) {
            std::size_t t = tall_from[std::size_t(c)];
            for (const auto& [p, r] : talls[std::size_t(c)]) {
                Tall& tall = talls_[t++];
                const WindowPrimitive& w = scene.primitives[std::size_t(p)];
                tall.bounds = bounds_of(w);
                tall.p = p;
                tall.edge_count = 0;
                for_each_edge<Edge>(w.polygon,
                                    [&](const Edge& e) { tall.edges[tall.edge_count++] = e; });
            }
        },
        chunks == 1 ? 1 : workers);
    const int bands = (rows + kBandRows - 1) / kBandRows;
    band_start_.assign(std::size_t(bands) + 1, 0);
    for (const auto& list : talls)
        for (const auto& [p, r] : list)
            for (int b = r.first / kBandRows; b <= r.second / kBandRows; ++b)
                ++band_start_[std::size_t(b) + 1];
    for (int b = 0; b < bands; ++b)
        band_start_[std::size_t(b) + 1] += band_start_[std::size_t(b)];
    band_talls_.resize(band_start_[std::size_t(bands)]);
    std::vector<std::uint32_t> fill(band_start_.begin(), band_start_.end() - 1);
    int t = 0;
    for (const auto& list : talls)
        for (const auto& [p, r] : list) {
            for (int b = r.first / kBandRows; b <= r.second / kBandRows; ++b)
                band_talls_[fill[std::size_t(b)]++] = t;
            ++t;
        }
}

bool Coverage::row_span(const WindowPrimitive& w, const Bounds& b, std::span<const Edge> edges,
                        int j, RowSpan& s) const {
    const double y0 = j, y1 = j + 1.0;
    const double ya = std::max(y0, b.ymin), yb = std::min(y1, b.ymax);
    if (!(yb > ya)) return false;
    // Full cover needs the shape to span the whole row; then, L(y) being convex and R(y)
    // concave for a convex shape, max L and min R over the row are at the row's bottom or top.
    const bool spans_row = b.ymin <= y0 && b.ymax >= y1;
    double xmin = INFINITY, xmax = -INFINITY, full_l = -INFINITY, full_r = INFINITY;
    if (w.shape == WindowPrimitive::Shape::Polygon) {
        // The polygon's extent within the row is reached at the ends of its edges clipped to
        // the row; max L and min R at the ends of the left and right edges.
        for (const Edge& e : edges) {
            const double lo = std::max(e.ylo, ya), hi = std::min(e.yhi, yb);
            if (lo > hi) continue;
            const double xa = e.x0 + e.slope * (lo - e.ylo), xb = e.x0 + e.slope * (hi - e.ylo);
            xmin = std::min({xmin, xa, xb});
            xmax = std::max({xmax, xa, xb});
            if (e.left)
                full_l = std::max({full_l, xa, xb});
            else
                full_r = std::min({full_r, xa, xb});
        }
        if (!spans_row) full_l = INFINITY, full_r = -INFINITY;
    } else {
        const double half = disc_half_width(w.radius, std::clamp(w.center.y, ya, yb) - w.center.y);
        full_l = INFINITY, full_r = -INFINITY;
        xmin = w.center.x - half;
        xmax = w.center.x + half;
        if (spans_row) {
            const double t = std::max(std::abs(y0 - w.center.y), std::abs(y1 - w.center.y));
            const double narrow = disc_half_width(w.radius, t);
            full_l = w.center.x - narrow;
            full_r = w.center.x + narrow;
        }
    }
    if (!(xmax > col0_) || !(xmin < col1_)) return false;
    s.touch0 = clamp_index(std::floor(xmin), col0_, col1_ - 1);
    s.touch1 = clamp_index(std::ceil(xmax) - 1, col0_, col1_ - 1);
    if (full_r > full_l) {
        s.full0 = clamp_index(std::ceil(full_l), col0_, col1_);
        s.full1 = clamp_index(std::floor(full_r) - 1, col0_ - 1, col1_ - 1);
    } else {
        s.full0 = col0_ + 1, s.full1 = col0_; // empty
    }
    return true;
}

template <class Visit> void Coverage::for_each_in_row(int j, Visit&& visit) const {
    if (row_start_.size() < 2) return;
    const std::span<const RowEntry> shorts = row_entries(j);
    const std::span<const int> talls = band((j - row0_) / kBandRows);
    auto s = shorts.rbegin();
    auto t = talls.rbegin();
    while (s != shorts.rend() || t != talls.rend()) {
        if (t == talls.rend() || (s != shorts.rend() && s->p > talls_[std::size_t(*t)].p)) {
            const RowEntry& e = *s++;
            if (e.span.touch0 > e.span.touch1) continue; // touches no pixel of the row
            if (!visit(e.p, e.span)) return;
        } else {
            const Tall& tall = talls_[std::size_t(*t++)];
            const Bounds& b = tall.bounds;
            if (!(b.ymax > j) || !(b.ymin < j + 1)) continue; // another row of its band
            RowSpan span;
            if (row_span(prim(tall.p), b, tall.edge_span(), j, span) && !visit(tall.p, span))
                return;
        }
    }
}

void Coverage::classify_row(int j, RowScratch& rs) const {
    const int width = col1_ - col0_;
    rs.head.assign(width, -1);
    rs.base.assign(width, -1);
    rs.links.clear();

    if (scene_.depth_test) {
        // First the nearest far depth of a full cover per pixel, then the touching primitives
        // that are not behind it everywhere in the pixel (ties kept: depth_prune decides).
        rs.touching.clear();
        rs.spans.clear();
        rs.occluder_far.assign(width, INFINITY);
        for_each_in_row(j, [&](int p, const RowSpan& s) {
            rs.touching.emplace_back(p, int(rs.spans.size()));
            rs.spans.push_back({s.touch0, s.touch1, s.full0, s.full1});
            const DepthPlane& d = planes_[p];
            const double rise = std::max(d.a, 0.0) + std::max(d.b, 0.0);
            for (int i = s.full0; i <= s.full1; ++i) {
                double& far = rs.occluder_far[i - col0_];
                far = std::min(far, d.at(i, j) + rise);
            }
            return true;
        });
        // Highest first (as visited), so that each pixel's list ends up ascending.
        for (const auto& [p, k] : rs.touching) {
            const auto& [t0, t1, f0, f1] = rs.spans[k];
            const DepthPlane& d = planes_[p];
            const double drop = std::min(d.a, 0.0) + std::min(d.b, 0.0);
            bool fetched = false;
            for (int i = t0; i <= t1; ++i)
                if (d.at(i, j) + drop <= rs.occluder_far[i - col0_] + kDepthTie) {
                    rs.push(i - col0_, 2 * p + (i >= f0 && i <= f1));
                    if (!fetched) prefetch(p), fetched = true;
                }
        }
        return;
    }

    // Painter's order, topmost first: next_open skips pixels already fully covered, so each
    // pixel's list gets the partial primitives above its base, pushed in front (bottommost
    // first), and a fully covered pixel costs one store.
    rs.next_open.resize(width + 1);
    std::iota(rs.next_open.begin(), rs.next_open.end(), 0);
    auto find = [&](int x) {
        while (rs.next_open[x] != x)
            x = rs.next_open[x] = rs.next_open[rs.next_open[x]];
        return x;
    };
    int open = width;
    if (open == 0) return;
    for_each_in_row(j, [&](int p, const RowSpan& s) {
        const int t0 = s.touch0 - col0_, t1 = s.touch1 - col0_;
        const int f0 = s.full0 - col0_, f1 = s.full1 - col0_;
        // (row_span's full range lies inside its touched one; the union is taken anyway.)
        const int last = f1 >= f0 ? std::max(t1, f1) : t1;
        bool fetched = false;
        for (int x = find(f1 >= f0 ? std::min(t0, f0) : t0); x <= last; x = find(x + 1)) {
            if (x >= f0 && x <= f1) {
                rs.base[x] = p;
                rs.next_open[x] = x + 1;
                --open;
            } else if (x >= t0 && x <= t1) {
                rs.push(x, p);
                if (!fetched) prefetch(p), fetched = true;
            }
        }
        return open > 0;
    });
}

bool Coverage::depth_prune(int i, int j, std::span<const int> entries,
                           std::vector<int>& kept) const {
    // q is hidden by a full cover p if p wins the depth test against q all over the pixel:
    // with D = z_q - z_p (affine, so its minimum over the pixel is at a corner), D > 0
    // everywhere when q comes first (it wins ties), D >= 0 when q comes later.
    kept.clear();
    for (int e : entries) {
        const int q = e >> 1;
        bool hidden = false;
        for (int f : entries) {
            const int p = f >> 1;
            if (!(f & 1) || p == q) continue;
            const DepthPlane& zq = planes_[q];
            const DepthPlane& zp = planes_[p];
            const double a = zq.a - zp.a, b = zq.b - zp.b;
            const double d_min = zq.at(i, j) - zp.at(i, j) + std::min(a, 0.0) + std::min(b, 0.0);
            if (q < p ? d_min > kDepthTie : d_min >= -kDepthTie) {
                hidden = true;
                break;
            }
        }
        if (!hidden) kept.push_back(q);
    }
    return kept.size() == 1 && std::any_of(entries.begin(), entries.end(),
                                           [&](int e) { return (e & 1) && (e >> 1) == kept[0]; });
}

// ---- Pixel integration ----------------------------------------------------------------------

void Coverage::add_pieces(int p, int owner, int i, int j, std::vector<Piece>& pieces) const {
    const WindowPrimitive& w = prim(p);
    const glm::dvec2 origin(i, j);
    if (w.shape == WindowPrimitive::Shape::Disc) {
        Piece arc;
        arc.owner = owner;
        arc.cx = w.center.x - origin.x;
        arc.cy = w.center.y - origin.y;
        arc.r = w.radius;
        arc.ylo = std::max(arc.cy - arc.r, 0.0);
        arc.yhi = std::min(arc.cy + arc.r, 1.0);
        if (!(arc.yhi > arc.ylo)) return;
        const double wide = disc_half_width(arc.r, std::clamp(arc.cy, arc.ylo, arc.yhi) - arc.cy);
        const double narrow = std::min(disc_half_width(arc.r, arc.ylo - arc.cy),
                                       disc_half_width(arc.r, arc.yhi - arc.cy));
        Piece left = arc, right = arc;
        left.curve = Curve::ArcLeft, left.role = Role::Opens;
        left.xlo = arc.cx - wide, left.xhi = arc.cx - narrow;
        right.curve = Curve::ArcRight, right.role = Role::Closes;
        right.xlo = arc.cx + narrow, right.xhi = arc.cx + wide;
        // Boundaries right of the pixel only matter after its right side: leave them out.
        if (left.xlo <= 1 + kMargin) pieces.push_back(left);
        if (right.xlo <= 1 + kMargin) pieces.push_back(right);
        return;
    }
    const std::size_t n = w.polygon.size();
    for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec2 a = w.polygon[k] - origin, b = w.polygon[next_vertex(k, n)] - origin;
        if (a.y == b.y) continue; // horizontal: the cross-section jumps there, at a piece end
        // Built from the lower end, so the two triangles sharing an edge get the same line.
        const glm::dvec2& low = a.y < b.y ? a : b;
        const glm::dvec2& high = a.y < b.y ? b : a;
        Piece e;
        e.owner = owner;
        // Counter-clockwise: edges going up bound the right side, going down the left.
        e.role = b.y > a.y ? Role::Closes : Role::Opens;
        e.ylo = std::max(low.y, 0.0);
        e.yhi = std::min(high.y, 1.0);
        if (!(e.yhi > e.ylo)) continue;
        e.slope = (high.x - low.x) / (high.y - low.y);
        e.y0 = e.ylo;
        e.x0 = low.x + e.slope * (e.ylo - low.y);
        const double x1 = e.at(e.yhi);
        e.xlo = std::min(e.x0, x1);
        e.xhi = std::max(e.x0, x1);
        if (e.xlo <= 1 + kMargin) pieces.push_back(e);
    }
}

// The boundaries of pixel (i, j): its sides, every primitive's pieces, where two primitives'
// depth order changes, and the filter's kinks; ps.ys starts with the pixel's bottom and top
// and the horizontal cuts among them.
void Coverage::collect_boundaries(int i, int j, std::span<const int> prims,
                                  const WeightSet* weights, PixelScratch& ps) const {
    const int K = int(prims.size());
    auto& pieces = ps.pieces;
    pieces.clear();
    pieces.push_back(vertical_line(0.0, Role::Enter));
    pieces.push_back(vertical_line(1.0, Role::Leave));
    for (int k = 0; k < K; ++k)
        add_pieces(prims[k], k, i, j, pieces);
    auto& ys = ps.ys;
    ys.assign({0.0, 1.0});
    if (scene_.depth_test) {
        ps.planes.resize(K);
        for (int k = 0; k < K; ++k) {
            const DepthPlane& d = prim(prims[k]).depth;
            ps.planes[k] = {d.a, d.b, d.at(i, j)}; // pixel-local
        }
        // Where the depth order of two primitives changes: the later one (l) wins where
        // z_l < z_k - kDepthTie, so the line is a x + b y + c = 0 with the planes'
        // difference shifted by the tie tolerance.
        for (int k = 0; k < K; ++k)
            for (int l = k + 1; l < K; ++l) {
                const double a = ps.planes[l].a - ps.planes[k].a;
                const double b = ps.planes[l].b - ps.planes[k].b;
                const double c = ps.planes[l].c - ps.planes[k].c + kDepthTie;
                const double lo = c + std::min(a, 0.0) + std::min(b, 0.0);
                const double hi = c + std::max(a, 0.0) + std::max(b, 0.0);
                if (lo >= 0 || hi <= 0) continue; // one order all over the pixel
                // Nearly horizontal (|a| tiny): treated as horizontal; within the pixel it
                // is so within |a / b| < 1e-12 px, an area error below 1e-12.
                if (std::abs(a) > 1e-12 * std::abs(b)) {
                    Piece s = vertical_line(-c / a, Role::Split);
                    s.slope = -b / a;
                    const double x1 = s.at(1.0);
                    s.xlo = std::min(s.x0, x1), s.xhi = std::max(s.x0, x1);
                    if (std::isfinite(s.x0) && std::isfinite(x1) && s.xhi >= -kMargin &&
                        s.xlo <= 1 + kMargin)
                        pieces.push_back(s);
                } else if (b != 0) {
                    push_if_inside(ys, -c / b, 0.0, 1.0);
                }
            }
    }
    if (weights) {
        for (double u : weights->kinks_u)
            pieces.push_back(vertical_line(u, Role::Split));
        for (double v : weights->kinks_v)
            ys.push_back(v);
    }
}

// The heights between which no boundary starts, ends or crosses another: within each such
// slab the boundaries' left-to-right order is fixed.
void Coverage::critical_ys(PixelScratch& ps) const {
    auto& pieces = ps.pieces;
    auto& ys = ps.ys;
    for (const Piece& pc : pieces) {
        push_if_inside(ys, pc.ylo, 0.0, 1.0);
        push_if_inside(ys, pc.yhi, 0.0, 1.0);
    }
    for (std::size_t a = 0; a < pieces.size(); ++a)
        for (std::size_t b = a + 1; b < pieces.size(); ++b)
            crossings(pieces[a], pieces[b], ys);
    std::sort(ys.begin(), ys.end());
    ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
}

// Adds the slab [ya, yb]'s visible integrals to out, sweeping its boundaries left to right.
void Coverage::sweep_slab(double ya, double yb, int K, const WeightSet* weights, PixelScratch& ps,
                          std::vector<double>& out) const {
    const int M = weights ? weights->count() : 1;
    const bool depth = scene_.depth_test;
    const double ym = 0.5 * (ya + yb);
    auto& pieces = ps.pieces;
    auto& counts = ps.counts;
    auto& events = ps.events;
    events.clear();
    for (int k = 0; k < int(pieces.size()); ++k)
        if (pieces[k].ylo < ym && ym < pieces[k].yhi) events.emplace_back(pieces[k].at(ym), k);
    std::sort(events.begin(), events.end());
    if (weights) slab_y_weights(ya, yb, *weights, ps);

    // Sweep left to right. `top` is the topmost covering primitive (painter's order).
    counts.assign(K, 0);
    int top = -1;
    bool inside = false;
    double x_prev = 0;
    auto integral = [&](int k, double x_mid, std::vector<double>& j_out) {
        if (weights)
            weighted_integrals(pieces[k], ya, yb, *weights, ps, j_out);
        else
            j_out.assign(1, area_integral(pieces[k], x_mid, ya, yb));
    };
    auto winner = [&](double x_cell) {
        if (!depth) return top;
        int best = -1;
        double best_z = 0;
        for (int k = 0; k < K; ++k) // in order, strictly nearer: earlier wins ties
            if (counts[k] > 0) {
                const double z = ps.planes[k].at(x_cell, ym);
                if (best < 0 || z < best_z - kDepthTie) best = k, best_z = z;
            }
        return best;
    };
    for (const auto& [x, k] : events) {
        const Piece& pc = pieces[k];
        if (inside) {
            integral(k, x, ps.j_cur);
            const int w = winner(0.5 * (x_prev + x));
            double* dst = &out[std::size_t(w >= 0 ? w : K) * M];
            for (int m = 0; m < M; ++m)
                dst[m] += ps.j_cur[m] - ps.j_prev[m];
            std::swap(ps.j_prev, ps.j_cur);
            x_prev = x;
        }
        switch (pc.role) {
        case Role::Opens:
            if (++counts[pc.owner] > 0 && pc.owner > top) top = pc.owner;
            break;
        case Role::Closes:
            if (--counts[pc.owner] <= 0 && pc.owner == top)
                while (top >= 0 && counts[top] <= 0)
                    --top;
            break;
        case Role::Split:
            break;
        case Role::Enter:
            inside = true;
            x_prev = x;
            integral(k, x, ps.j_prev);
            break;
        case Role::Leave:
            inside = false;
            break;
        }
        if (pc.role == Role::Leave) break;
    }
}

void Coverage::integrate(int i, int j, std::span<const int> prims, const WeightSet* weights,
                         PixelScratch& ps, std::vector<double>& out) const {
    const int K = int(prims.size());
    const int M = weights ? weights->count() : 1;
    out.assign(std::size_t(K + 1) * M, 0.0);
    collect_boundaries(i, j, prims, weights, ps);
    critical_ys(ps);
    for (std::size_t s = 0; s + 1 < ps.ys.size(); ++s)
        sweep_slab(ps.ys[s], ps.ys[s + 1], K, weights, ps, out);
}

double Coverage::polygon_area_in_pixel(int p, int i, int j) const {
    // area = integral over the pixel's height of |[L, R] ^ [0, 1]|
    //      = sum over right edges of the integral of clamp(x(y), 0, 1), minus the same over
    //        left edges (each height has one of each).
    double area = 0;
    for_each_edge<Edge>(
        prim(p).polygon,
        [&](const Edge& e) {
            const double ya = std::max(e.ylo, double(j)), yb = std::min(e.yhi, j + 1.0);
            const double x_at_ya = e.x0 + e.slope * (ya - e.ylo) - i;
            const double part = clamped_line_integral(x_at_ya, e.slope, yb - ya);
            area += e.left ? -part : part;
        },
        double(j), j + 1.0);
    return std::clamp(area, 0.0, 1.0);
}

bool Coverage::few_polygons(int i, int j, std::span<const int> prims, PixelScratch& ps,
                            std::vector<double>& out) const {
    const int K = int(prims.size());
    if (K > kManyPolygons) return false;
    for (int p : prims)
        if (prim(p).shape != WindowPrimitive::Shape::Polygon) return false;

    // Bottom to top. Painter: as listed. Depth test: k is under l all over the pixel when
    // D = z_l - z_k + kDepthTie < 0 there (l wins, as sweep_slab's winner decides), over l
    // when D >= 0 there; D is affine, so its range over the pixel is at the corners. A pair
    // whose order changes inside the pixel, or ties that do not make an order, go to the
    // slab sweep.
    auto& order = ps.order;
    order.resize(std::size_t(K));
    std::iota(order.begin(), order.end(), 0);
    if (scene_.depth_test) {
        int* const below = ps.below; // how many of the others are under each
        std::fill(below, below + K, 0);
        for (int k = 0; k < K; ++k)
            for (int l = k + 1; l < K; ++l) {
                const DepthPlane& zk = prim(prims[k]).depth;
                const DepthPlane& zl = prim(prims[l]).depth;
                const double a = zl.a - zk.a, b = zl.b - zk.b;
                const double c = zl.at(i, j) - zk.at(i, j) + kDepthTie;
                const double lo = c + std::min(a, 0.0) + std::min(b, 0.0);
                const double hi = c + std::max(a, 0.0) + std::max(b, 0.0);
                if (lo >= 0)
                    ++below[k];
                else if (hi <= 0)
                    ++below[l];
                else
                    return false;
            }
        std::sort(order.begin(), order.end(), [&](int x, int y) { return below[x] < below[y]; });
        for (int t = 0; t < K; ++t) // a total order has the counts 0, 1, ..., K - 1
            if (below[order[t]] != t) return false;
    }

    if (K > kFewPolygons) {
        many_polygons(i, j, prims, ps, out);
        return true;
    }

    // Each candidate clipped to the pixel, in pixel-local coordinates. A side no vertex lies
    // beyond is skipped: clip_axis would return its input unchanged (at 1M triangles most are
    // smaller than a pixel and cross one or two of its sides).
    const glm::dvec2 origin(i, j);
    auto clip_side = [&](std::vector<glm::dvec2>& poly, int axis, double value, double sign) {
        for (const glm::dvec2& v : poly)
            if (sign * (v[axis] - value) < 0) {
                clip_axis(poly, axis, value, sign, ps.clip_b);
                std::swap(poly, ps.clip_b);
                return;
            }
    };
    for (int k = 0; k < K; ++k) {
        auto& local = ps.clipped[k];
        local.clear();
        for (const glm::dvec2& v : prim(prims[k]).polygon)
            local.push_back(v - origin);
        clip_side(local, 0, 0.0, 1.0);
        clip_side(local, 0, 1.0, -1.0);
        clip_side(local, 1, 0.0, 1.0);
        clip_side(local, 1, 1.0, -1.0);
    }
    // The part of clipped[k] inside every polygon of `mask` (bits over positions in order).
    auto area_within = [&](int k, unsigned mask) {
        ps.clip_a = ps.clipped[k];
        for (int t = 0; t < K && ps.clip_a.size() >= 3; ++t) {
            if (!(mask >> t & 1u)) continue;
            const auto& poly = prim(prims[order[t]]).polygon;
            for (std::size_t e = 0; e < poly.size() && ps.clip_a.size() >= 3; ++e) {
                clip_left_of(ps.clip_a, poly[e] - origin, poly[next_vertex(e, poly.size())] - origin,
                             ps.clip_b);
                std::swap(ps.clip_a, ps.clip_b);
            }
        }
        return ps.clip_a.size() >= 3 ? shoelace(ps.clip_a) : 0.0;
    };
    // Visible part of the one at position t: inclusion-exclusion over the ones above it,
    // area(P \ (Q1 u ... u Qm)) = sum over subsets S of (-1)^|S| area(P n (n S)).
    out.assign(std::size_t(K) + 1, 0.0);
    double covered = 0;
    for (int t = 0; t < K; ++t) {
        const int k = order[t];
        const unsigned above = ((1u << K) - 1) & ~((2u << t) - 1);
        double visible = 0;
        for (unsigned s = above;; s = (s - 1) & above) { // every subset of `above`
            const double a = area_within(k, s);
            visible += std::popcount(s) % 2 ? -a : a;
            if (s == 0) break;
        }
        // A part hidden exactly (an identical polygon on top, a shared edge) leaves the
        // rounding of the sum, ~1e-17: it is none, as the sweep finds it. 1e-14 is the
        // agreement of independent exact computations (reference.h), far below a float.
        out[std::size_t(k)] = visible < kRoundingNoise ? 0.0 : std::min(visible, 1.0);
        covered += out[std::size_t(k)];
    }
    const double uncovered = 1.0 - covered;
    out[std::size_t(K)] = uncovered < kRoundingNoise ? 0.0 : std::min(uncovered, 1.0);
    return true;
}

void Coverage::many_polygons(int i, int j, std::span<const int> prims, PixelScratch& ps,
                             std::vector<double>& out) const {
    const int K = int(prims.size());
    const glm::dvec2 origin(i, j);
    // The uncovered part of the pixel, as disjoint convex pieces: at first the pixel itself.
    auto& region_v = ps.region_v;
    auto& region = ps.region;
    region_v.assign({{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}});
    region.assign(1, {0, 4});
    auto keep = [](const std::vector<glm::dvec2>& poly, std::vector<glm::dvec2>& v,
                   std::vector<std::pair<int, int>>& pieces) {
        if (poly.size() < 3) return;
        pieces.emplace_back(int(v.size()), int(poly.size()));
        v.insert(v.end(), poly.begin(), poly.end());
    };
    out.assign(std::size_t(K) + 1, 0.0);
    double covered = 0;
    // Top down: each polygon shows where it meets the uncovered pieces, and cuts them: a
    // piece C becomes C n P (visible, dropped) and, edge by edge, the parts of C outside P.
    for (int t = K - 1; t >= 0 && !region.empty(); --t) {
        const int k = ps.order[std::size_t(t)];
        const auto& poly = prim(prims[std::size_t(k)]).polygon;
        const Bounds pb = bounds_of(prim(prims[std::size_t(k)]));
        const double px0 = pb.xmin - i, px1 = pb.xmax - i, py0 = pb.ymin - j, py1 = pb.ymax - j;
        auto& next_v = ps.next_v;
        auto& next_region = ps.next_region;
        next_v.clear();
        next_region.clear();
        double visible = 0;
        for (const auto& [first, count] : region) {
            const glm::dvec2* c = region_v.data() + first;
            double cx0 = c[0].x, cx1 = c[0].x, cy0 = c[0].y, cy1 = c[0].y;
            for (int v = 1; v < count; ++v) {
                cx0 = std::min(cx0, c[v].x), cx1 = std::max(cx1, c[v].x);
                cy0 = std::min(cy0, c[v].y), cy1 = std::max(cy1, c[v].y);
            }
            ps.clip_a.assign(c, c + count);
            if (cx0 >= px1 || cx1 <= px0 || cy0 >= py1 || cy1 <= py0) { // boxes apart
                keep(ps.clip_a, next_v, next_region);
                continue;
            }
            for (std::size_t e = 0; e < poly.size() && ps.clip_a.size() >= 3; ++e) {
                const glm::dvec2 p = poly[e] - origin, q = poly[next_vertex(e, poly.size())] - origin;
                split_by_line(ps.clip_a, p, q, ps.clip_b, ps.clip_out); // inside, outside
                keep(ps.clip_out, next_v, next_region);
                std::swap(ps.clip_a, ps.clip_b);
            }
            if (ps.clip_a.size() >= 3) visible += shoelace(ps.clip_a);
        }
        std::swap(region_v, next_v);
        std::swap(region, next_region);
        // As in few_polygons: below 1e-14 is rounding (slivers along shared edges).
        out[std::size_t(k)] = visible < kRoundingNoise ? 0.0 : std::min(visible, 1.0);
        covered += out[std::size_t(k)];
    }
    const double uncovered = 1.0 - covered;
    out[std::size_t(K)] = uncovered < kRoundingNoise ? 0.0 : std::min(uncovered, 1.0);
}

void Coverage::visible(int x, int j, const RowScratch& rs, const WeightSet* weights,
                       PixelScratch& ps, VisibleParts& parts) const {
    const int i = col0_ + x;
    const int M = weights ? weights->count() : 1;
    parts.M = M;
    parts.who.clear();
    parts.values.clear();
    parts.slow = false;
    auto whole = [&](int who) { // `who` alone covers the pixel
        parts.who.push_back(who);
        if (weights)
            parts.values = weights->full;
        else
            parts.values.push_back(1.0);
    };
    // The candidates (ascending) and what shows where none of them does (base).
    auto& prims = ps.prims;
    int base = -1;
    if (!scene_.depth_test) {
        base = rs.base[x];
        if (rs.head[x] < 0) return whole(base); // -1: nothing touches it
        prims.clear();
        for (int h = rs.head[x]; h >= 0; h = rs.links[h].second)
            prims.push_back(rs.links[h].first);
    } else {
        auto& entries = ps.entries; // ascending, as the list is
        entries.clear();
        for (int h = rs.head[x]; h >= 0; h = rs.links[h].second)
            entries.push_back(rs.links[h].first);
        if (entries.empty()) return whole(-1);
        if (entries.size() == 1 && (entries[0] & 1)) return whole(entries[0] >> 1);
        if (depth_prune(i, j, entries, prims)) return whole(prims[0]);
    }

    // One partial polygon over its base: clip it against the pixel.
    if (!weights && prims.size() == 1 && prim(prims[0]).shape == WindowPrimitive::Shape::Polygon) {
        const double a = polygon_area_in_pixel(prims[0], i, j);
        parts.who = {prims[0], base};
        parts.values = {a, 1.0 - a};
        return;
    }
    parts.who.assign(prims.begin(), prims.end());
    parts.who.push_back(base);
    // Overlapping polygons (up to kManyPolygons): clipping; anything else: the slab sweep.
    if (!weights && few_polygons(i, j, prims, ps, parts.values)) return;
    parts.slow = true;
    integrate(i, j, prims, weights, ps, parts.values);
}

} // namespace aa::ref::detail
