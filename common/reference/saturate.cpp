// render_saturate: per row, every primitive touching it in the given order, its exact area in
// each pixel (coverage.h) blended into a destination row kept as the target would keep it.
#include "reference/saturate.h"

#include "core/parallel.h"
#include "reference/coverage.h"
#include "reference/window_geometry.h"

#include <cmath>

namespace aa::ref {
namespace {

// The x extent of primitive w within the row [ya, yb] (inside its y range): false when it has
// no height there (then it covers no area in the row).
bool row_extent(const WindowPrimitive& w, double ya, double yb, double& x0, double& x1) {
    if (!(yb > ya)) return false;
    x0 = INFINITY, x1 = -INFINITY;
    if (w.shape == WindowPrimitive::Shape::Disc) {
        const double half = disc_half_width(w.radius, std::clamp(w.center.y, ya, yb) - w.center.y);
        x0 = w.center.x - half, x1 = w.center.x + half;
        return half > 0;
    }
    const std::size_t n = w.polygon.size();
    for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec2 &p = w.polygon[k], &q = w.polygon[(k + 1) % n];
        const double lo = std::max(ya, std::min(p.y, q.y)), hi = std::min(yb, std::max(p.y, q.y));
        if (lo > hi) continue;
        if (p.y == q.y) {
            x0 = std::min({x0, p.x, q.x}), x1 = std::max({x1, p.x, q.x});
            continue;
        }
        for (double y : {lo, hi}) {
            const double x = std::clamp(p.x + (y - p.y) * ((q.x - p.x) / (q.y - p.y)),
                                        std::min(p.x, q.x), std::max(p.x, q.x));
            x0 = std::min(x0, x), x1 = std::max(x1, x);
        }
    }
    return x1 > x0;
}

struct Quantizer {
    double levels; // 2^bits - 1, or 0 for no rounding
    double operator()(double v) const {
        v = std::clamp(v, 0.0, 1.0);
        return levels > 0 ? std::round(v * levels) / levels : v;
    }
};

// One fragment of colour (rgb, alpha) blended into destination d.
void blend(CoverageBlend mode, const Quantizer& q, const glm::dvec4& colour, double alpha,
           glm::dvec4& d) {
    const double as = q(alpha);
    const glm::dvec3 cs(q(colour.r), q(colour.g), q(colour.b));
    if (mode == CoverageBlend::Saturate) {
        const double f = std::min(as, 1.0 - d.a); // GL_SRC_ALPHA_SATURATE; alpha factor 1
        for (int c = 0; c < 3; ++c)
            d[c] = q(d[c] + f * cs[c]);
        d.a = q(d.a + as);
    } else {
        for (int c = 0; c < 3; ++c)
            d[c] = q(as * cs[c] + (1.0 - as) * d[c]);
        d.a = q(as + (1.0 - as) * d.a); // alpha blended with (ONE, ONE_MINUS_SRC_ALPHA)
    }
}

} // namespace

double primitive_area(const WindowScene& scene, std::size_t p, int i, int j) {
    const detail::Coverage coverage(scene, i, i + 1, j, j + 1);
    if (scene.primitives[p].shape == WindowPrimitive::Shape::Polygon)
        return coverage.polygon_area_in_pixel(int(p), i, j);
    detail::PixelScratch ps;
    std::vector<double> out;
    const int prims[1] = {int(p)};
    coverage.integrate(i, j, prims, nullptr, ps, out);
    return std::clamp(out[0], 0.0, 1.0);
}

Image render_saturate(const WindowScene& scene, const SaturateOptions& options) {
    refuse_parts(scene, "saturate model");
    const int W = scene.width, H = scene.height;
    Image image(W, H);
    if (W <= 0 || H <= 0) return image;
    const Quantizer q{options.quantize_bits > 0 ? std::ldexp(1.0, options.quantize_bits) - 1 : 0};
    // The exact engine with its depth test off: integrate() of one primitive is then its own
    // area whatever the scene asks.
    WindowScene painter = scene;
    painter.depth_test = false;
    const detail::Coverage coverage(painter, 0, W, 0, H);

    // The primitives touching each row, in the given order.
    std::vector<std::vector<int>> rows(H);
    for (std::size_t p = 0; p < scene.primitives.size(); ++p) {
        const Bounds b = bounds_of(scene.primitives[p]);
        const int r0 = clamp_index(std::floor(b.ymin), 0, H - 1);
        const int r1 = clamp_index(std::ceil(b.ymax) - 1, 0, H - 1);
        if (!(b.ymax > 0) || !(b.ymin < H)) continue;
        for (int j = r0; j <= r1; ++j)
            rows[j].push_back(int(p));
    }

    parallel_for(
        H,
        [&](int j) {
            thread_local detail::PixelScratch ps;
            thread_local std::vector<double> out;
            std::vector<glm::dvec4> row(
                std::size_t(W), options.blend == CoverageBlend::Saturate
                                    ? glm::dvec4(0.0)
                                    : glm::dvec4(q(scene.background.r), q(scene.background.g),
                                                 q(scene.background.b), q(scene.background.a)));
            for (int p : rows[j]) {
                const WindowPrimitive& w = scene.primitives[std::size_t(p)];
                const Bounds b = bounds_of(w);
                double x0, x1;
                if (!row_extent(w, std::max(double(j), b.ymin), std::min(j + 1.0, b.ymax), x0, x1))
                    continue;
                if (!(x1 > 0) || !(x0 < W)) continue;
                const int i0 = clamp_index(std::floor(x0), 0, W - 1);
                const int i1 = clamp_index(std::ceil(x1) - 1, 0, W - 1);
                for (int i = i0; i <= i1; ++i) {
                    double area;
                    if (w.shape == WindowPrimitive::Shape::Polygon) {
                        area = coverage.polygon_area_in_pixel(p, i, j);
                    } else {
                        const int prims[1] = {p};
                        coverage.integrate(i, j, prims, nullptr, ps, out);
                        area = std::clamp(out[0], 0.0, 1.0);
                    }
                    if (area > 0) blend(options.blend, q, w.color, w.color.a * area, row[i]);
                }
            }
            for (int i = 0; i < W; ++i) {
                // Saturate: the background last, as a window-filling polygon of alpha 1.
                if (options.blend == CoverageBlend::Saturate)
                    blend(CoverageBlend::Saturate, q, scene.background, 1.0, row[i]);
                image.set(i, j, glm::vec4(row[i]));
            }
        },
        options.threads);
    return image;
}

Image render_saturate(const Scene& scene, const SaturateOptions& options) {
    return render_saturate(to_window(scene, {0.0, 0.0}, 0.0, options.threads), options);
}

} // namespace aa::ref
