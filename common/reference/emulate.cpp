// render_emulated: what a correct GL rasterizer produces by point sampling.
//
// Per pass (one Sample): the window geometry GL would rasterize (jittered or not, at the
// sample's time), with vertex positions snapped to the subpixel grid, polygons split into the
// triangle fan GL draws, and each triangle tested at the pass's sample point of every pixel
// with exact edge functions and a fill rule for samples exactly on an edge. The passes are
// then weighted and summed, optionally quantising each pass's colour like an RGBA8 buffer.
#include "core/parallel.h"
#include "reference/reference.h"
#include "reference/window_geometry.h"

#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <tuple>

namespace aa::ref {
namespace {

double cross(const glm::dvec2& a, const glm::dvec2& b) {
    return a.x * b.y - a.y * b.x;
}

// The edge function of p->q at s (> 0 left of the edge, inside a counter-clockwise triangle).
// Always evaluated from the lexicographically smaller end, so the two triangles sharing an edge
// get exactly opposite values and a sample on it is never counted by both or by neither.
double edge_value(const glm::dvec2& p, const glm::dvec2& q, const glm::dvec2& s) {
    if (p.x < q.x || (p.x == q.x && p.y < q.y)) return cross(q - p, s - p);
    return -cross(p - q, s - q);
}

// Whether edge p->q of a counter-clockwise triangle (y up) owns the samples lying on it. With
// the edge function E(s) = a x + b y + c, positive inside, the interior normal (a, b) is
// (-d.y, d.x) for d = q - p. A non-horizontal edge is a left edge when its interior lies to
// its right (a > 0, d.y < 0) and a right edge otherwise (a < 0); a horizontal one (a = 0) is a
// top edge when the interior lies below it (b < 0, d.x < 0) and a bottom edge otherwise. The
// rule names the side that owns: x-side for slanted and vertical edges, y-side for horizontal.
// Each edge shared by two triangles is a left edge of one and a right edge of the other (or top
// and bottom), so whichever side owns, a sample on it is counted exactly once.
bool owns_samples(const glm::dvec2& p, const glm::dvec2& q, FillRule rule) {
    const glm::dvec2 d = q - p;
    const bool left_owns = rule == FillRule::TopLeft || rule == FillRule::BottomLeft;
    const bool top_owns = rule == FillRule::TopLeft || rule == FillRule::TopRight;
    if (d.y < 0) return left_owns;  // a left edge
    if (d.y > 0) return !left_owns; // a right edge
    return d.x < 0 ? top_owns : !top_owns;
}

// Steps per pixel of the vertex grid (0: no snapping).
double snap_scale(const EmulateOptions& opt) {
    if (opt.subpixel_scale > 0.0) return opt.subpixel_scale;
    return opt.subpixel_bits > 0 ? std::ldexp(1.0, opt.subpixel_bits) : 0.0;
}

double snap(double v, double scale) {
    if (scale <= 0.0) return v;
    return std::nearbyint(v * scale) / scale; // round to nearest, ties to even
}

struct EmuPrim {
    bool disc = false;
    glm::dvec2 v[3];        // triangle, counter-clockwise
    bool owns[3] = {};      // edge v[k] -> v[k+1] owns samples on it
    glm::dvec2 center{0.0}; // disc
    double radius = 0;
    DepthPlane depth;
    glm::dvec4 color{0.0}; // already quantised if the passes are

    bool inside(const glm::dvec2& s) const {
        if (disc) {
            const glm::dvec2 d = s - center;
            return glm::dot(d, d) <= radius * radius;
        }
        for (int k = 0; k < 3; ++k) {
            const double e = edge_value(v[k], v[(k + 1) % 3], s);
            if (e < 0 || (e == 0 && !owns[k])) return false;
        }
        return true;
    }

    // The cross-section [L, R] at height y (an over-estimate is fine: inside() decides).
    std::pair<double, double> cross_section(double y) const {
        if (disc) {
            const double h = disc_half_width(radius, y - center.y);
            return {center.x - h, center.x + h};
        }
        return ref::cross_section(std::span<const glm::dvec2>(v, 3), y);
    }
};

glm::dvec4 quantize(const glm::dvec4& c, int bits) {
    if (bits <= 0) return c;
    glm::dvec4 q;
    for (int k = 0; k < 4; ++k) {
        if (bits == 8) {
            q[k] = aa::quantize8(float(c[k])); // bit for bit what write_image and GL's RGBA8 do
        } else {
            const double levels = std::ldexp(1.0, bits) - 1;
            q[k] = std::floor(std::clamp(c[k], 0.0, 1.0) * levels + 0.5) / levels;
        }
    }
    return q;
}

// One rasterizable geometry: snapped triangles and discs, bucketed by bands of y.
struct PassGeometry {
    std::vector<EmuPrim> prims;
    std::vector<Bounds> boxes; // prims[p]'s bounds, contiguous for the row loop's rejections
    std::vector<std::vector<int>> bands;
    double y0 = 0; // y where band 0 starts
    static constexpr double kBand = 8;

    int band_of(double y) const {
        const double b = std::floor((y - y0) / kBand);
        return clamp_index(b, 0, int(bands.size()) - 1);
    }
};

std::shared_ptr<PassGeometry> build_geometry(const WindowScene& ws, const EmulateOptions& opt) {
    auto g = std::make_shared<PassGeometry>();
    auto add = [&](const EmuPrim& e) {
        g->prims.push_back(e);
        if (e.disc)
            g->boxes.push_back({e.center.x - e.radius, e.center.x + e.radius, e.center.y - e.radius,
                                e.center.y + e.radius});
        else
            g->boxes.push_back({std::min({e.v[0].x, e.v[1].x, e.v[2].x}),
                                std::max({e.v[0].x, e.v[1].x, e.v[2].x}),
                                std::min({e.v[0].y, e.v[1].y, e.v[2].y}),
                                std::max({e.v[0].y, e.v[1].y, e.v[2].y})});
    };
    const double scale = snap_scale(opt);
    for (const WindowPrimitive& w : ws.primitives) {
        EmuPrim e;
        e.color = quantize(w.color, opt.pass_quantization_bits);
        if (w.shape == WindowPrimitive::Shape::Disc) {
            e.disc = true;
            e.center = {snap(w.center.x, scale), snap(w.center.y, scale)};
            e.radius = w.radius;
            e.depth = w.depth;
            add(e);
            continue;
        }
        // GL draws a clipped polygon as a fan of triangles, each snapped and tested alone; the
        // wide-line rectangle likewise as its two triangles.
        for (std::size_t k = 1; k + 1 < w.polygon.size(); ++k) {
            const glm::dvec2 corner[3] = {w.polygon[0], w.polygon[k], w.polygon[k + 1]};
            std::vector<glm::dvec3> snapped;
            for (const auto& c : corner)
                snapped.emplace_back(snap(c.x, scale), snap(c.y, scale), w.depth.at(c.x, c.y));
            const double twice_area =
                cross(glm::dvec2(snapped[1] - snapped[0]), glm::dvec2(snapped[2] - snapped[0]));
            if (twice_area == 0) continue;                         // GL draws nothing
            if (twice_area < 0) std::swap(snapped[1], snapped[2]); // snapping flipped it
            for (int m = 0; m < 3; ++m)
                e.v[m] = glm::dvec2(snapped[m]);
            for (int m = 0; m < 3; ++m)
                e.owns[m] = owns_samples(e.v[m], e.v[(m + 1) % 3], opt.fill_rule);
            e.depth = plane_through(snapped); // GL interpolates z over the snapped triangle
            add(e);
        }
    }
    // Bands over y in [-16, H + 16): wide-filter samples may lie a little outside the window.
    g->y0 = -16;
    g->bands.resize(std::size_t(std::ceil((ws.height + 32) / PassGeometry::kBand)));
    for (int p = 0; p < int(g->prims.size()); ++p)
        for (int b = g->band_of(g->boxes[p].ymin); b <= g->band_of(g->boxes[p].ymax); ++b)
            g->bands[b].push_back(p);
    return g;
}

struct Pass {
    std::shared_ptr<PassGeometry> geometry;
    glm::dvec2 sample; // where in each pixel this pass samples its geometry
    double weight;
};

struct RowBuffers {
    std::vector<int> winner, next_open;
    std::vector<double> depth;
    std::vector<glm::dvec4> sum;
};

// The pixels of row j whose sample point lies inside e: an interval, since e is convex and
// the fill rule keeps it so (each edge's half-plane is open or closed). Empty: first > last.
std::pair<int, int> row_interval(const EmuPrim& e, double y, double sx, int width) {
    const auto [l, r] = e.cross_section(y);
    if (!(r >= l)) return {1, 0};
    // The cross-section is exact to ~1e-12 px: one pixel of margin on each side is plenty.
    const int a = clamp_index(std::floor(l - sx) - 1, 0, width - 1);
    const int b = clamp_index(std::ceil(r - sx) + 1, 0, width - 1);
    int first = a;
    while (first <= b && !e.inside({first + sx, y}))
        ++first;
    if (first > b) return {1, 0};
    int last = b;
    while (last > first && !e.inside({last + sx, y}))
        --last;
    return {first, last};
}

} // namespace

Image render_emulated(const Scene& scene, std::span<const Sample> samples,
                      const EmulateOptions& opt) {
    const int W = scene.width, H = scene.height;
    // One geometry per distinct (offset, time): Fixed passes at one time share theirs.
    std::map<std::tuple<double, double, double>, std::shared_ptr<PassGeometry>> cache;
    std::vector<Pass> passes;
    for (const Sample& s : samples) {
        const bool jittered = opt.geometry == Geometry::Jittered;
        const glm::dvec2 offset = jittered ? glm::dvec2(0.5) - s.position : glm::dvec2(0.0);
        auto& g = cache[{offset.x, offset.y, s.time}];
        if (!g) g = build_geometry(to_window(scene, offset, s.time), opt);
        passes.push_back({g, jittered ? glm::dvec2(0.5) : s.position, s.weight});
    }
    const glm::dvec4 background = quantize(scene.background, opt.pass_quantization_bits);

    Image image(W, H);
    parallel_for(
        H,
        [&](int j) {
            thread_local RowBuffers rb;
            rb.sum.assign(W, glm::dvec4(0.0));
            for (const Pass& pass : passes) {
                const PassGeometry& g = *pass.geometry;
                const double y = j + pass.sample.y, sx = pass.sample.x;
                rb.winner.assign(W, -1);
                const std::vector<int>& band = g.bands[g.band_of(y)];
                if (!scene.depth_test) {
                    // Topmost first; each pixel takes the first primitive that claims it.
                    rb.next_open.resize(W + 1);
                    std::iota(rb.next_open.begin(), rb.next_open.end(), 0);
                    auto find = [&](int x) {
                        while (rb.next_open[x] != x)
                            x = rb.next_open[x] = rb.next_open[rb.next_open[x]];
                        return x;
                    };
                    int open = W;
                    for (auto it = band.rbegin(); it != band.rend() && open > 0; ++it) {
                        // Cheap rejection first: no unclaimed pixel under the bounding box.
                        const Bounds& b = g.boxes[*it];
                        if (y < b.ymin || y > b.ymax) continue;
                        const int x0 = clamp_index(std::floor(b.xmin - sx), 0, W - 1);
                        if (find(x0) > clamp_index(std::ceil(b.xmax - sx), -1, W - 1)) continue;
                        const auto [first, last] = row_interval(g.prims[*it], y, sx, W);
                        for (int x = find(first); x <= last; x = find(x + 1)) {
                            rb.winner[x] = *it;
                            rb.next_open[x] = x + 1;
                            --open;
                        }
                    }
                } else {
                    rb.depth.assign(W, 0.0);
                    for (int p : band) {
                        if (y < g.boxes[p].ymin || y > g.boxes[p].ymax) continue;
                        const EmuPrim& e = g.prims[p];
                        const auto [first, last] = row_interval(e, y, sx, W);
                        for (int x = first; x <= last; ++x) {
                            const double z = e.depth.at(x + sx, y);
                            if (rb.winner[x] < 0 || z < rb.depth[x] - kDepthTie) // as render_exact
                                rb.winner[x] = p, rb.depth[x] = z;
                        }
                    }
                }
                for (int x = 0; x < W; ++x)
                    rb.sum[x] +=
                        pass.weight * (rb.winner[x] < 0 ? background : g.prims[rb.winner[x]].color);
            }
            for (int x = 0; x < W; ++x)
                image.set(x, j, glm::vec4(rb.sum[x]));
        },
        opt.threads);
    return image;
}

} // namespace aa::ref
