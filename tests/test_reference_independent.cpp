// The exact reference against computations that share none of its code or method:
//  - triangles: per pixel, front-to-back convex clipping. The visible part of a triangle is
//    (triangle ^ pixel) minus every polygon drawn later (painter) or minus, for every other
//    triangle, the half-plane where that one wins the depth test (depth). Convex minus convex
//    is split into convex pieces with Sutherland-Hodgman; the areas are summed.
//  - discs, lines and triangles together: per pixel, the visible length of each primitive on a
//    horizontal line is computed exactly in 1D (interval arithmetic), and integrated over the
//    pixel's height by adaptive Simpson quadrature.
#include "reference/reference.h"
#include "reference_test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

using namespace aa;
using namespace aa::ref;
using namespace aa::ref::test;

namespace {

using Poly = std::vector<glm::dvec2>;

Poly poly_of(const WindowPrimitive& w) {
    return {w.polygon.begin(), w.polygon.end()};
}

double area(const Poly& p) {
    double twice = 0;
    for (std::size_t k = 0; k < p.size(); ++k) {
        const auto& a = p[k];
        const auto& b = p[(k + 1) % p.size()];
        twice += a.x * b.y - a.y * b.x;
    }
    return 0.5 * twice;
}

// Keeps the part of convex `p` where n . x <= c.
Poly clip(const Poly& p, glm::dvec2 n, double c) {
    Poly out;
    for (std::size_t k = 0; k < p.size(); ++k) {
        const auto& a = p[k];
        const auto& b = p[(k + 1) % p.size()];
        const double da = c - glm::dot(n, a), db = c - glm::dot(n, b);
        if (da >= 0) out.push_back(a);
        if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
    }
    return out.size() >= 3 ? out : Poly{};
}

// n . x <= c keeps the left (inside) of the counter-clockwise edge a -> b.
void inside_of_edge(glm::dvec2 a, glm::dvec2 b, glm::dvec2& n, double& c) {
    const glm::dvec2 d = b - a;
    n = {d.y, -d.x};
    c = glm::dot(n, a);
}

// The convex pieces of p outside convex q: peel off, edge by edge of q, the part of p beyond
// that edge; what stays inside all edges is p ^ q, which is dropped.
void subtract(const Poly& p, const Poly& q, std::vector<Poly>& out) {
    Poly rest = p;
    for (std::size_t k = 0; k < q.size() && !rest.empty(); ++k) {
        glm::dvec2 n;
        double c;
        inside_of_edge(q[k], q[(k + 1) % q.size()], n, c);
        const Poly outside = clip(rest, -n, -c);
        if (!outside.empty() && area(outside) > 0) out.push_back(outside);
        rest = clip(rest, n, c);
    }
}

Poly pixel_square(int i, int j) {
    return {{i, j}, {i + 1.0, j}, {i + 1.0, j + 1.0}, {i, j + 1.0}};
}

Poly intersect(const Poly& p, const Poly& q) {
    Poly r = p;
    for (std::size_t k = 0; k < q.size() && !r.empty(); ++k) {
        glm::dvec2 n;
        double c;
        inside_of_edge(q[k], q[(k + 1) % q.size()], n, c);
        r = clip(r, n, c);
    }
    return r;
}

double visible_area(Poly piece, const std::vector<Poly>& occluders) {
    std::vector<Poly> pieces{std::move(piece)}, next;
    for (const Poly& q : occluders) {
        next.clear();
        for (const Poly& p : pieces)
            subtract(p, q, next);
        pieces.swap(next);
    }
    double sum = 0;
    for (const Poly& p : pieces)
        sum += area(p);
    return sum;
}

Scene random_triangles(int w, int h, int n, unsigned seed, double spread) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(0, w), uy(0, h), off(-spread, spread), uc(0, 1);
    Scene s = pixel_scene(w, h);
    s.background = {0.2, 0.1, 0.4, 1.0};
    for (int k = 0; k < n; ++k) {
        const glm::dvec2 c(ux(rng), uy(rng));
        Primitive p;
        for (int v = 0; v < 3; ++v)
            p.vertices.push_back({c.x + off(rng), c.y + off(rng), 0});
        p.color = {uc(rng), uc(rng), uc(rng), 1};
        s.primitives.push_back(p);
    }
    return s;
}

double max_channel_diff(const glm::dvec4& a, const glm::vec4& b) {
    double worst = 0;
    for (int k = 0; k < 4; ++k)
        worst = std::max(worst, std::abs(a[k] - double(b[k])));
    return worst;
}

} // namespace

TEST_CASE("independent: painter's order on random heavily overlapping triangles") {
    for (unsigned seed : {1u, 2u, 3u}) {
        // 120 triangles of ~5 px^2 each: ~9 layers over every pixel of the 8 x 8 window.
        const Scene s = random_triangles(8, 8, 120, seed, 4.0);
        const WindowScene w = to_window(s);
        const Image image = render_exact(s).image;
        double worst_area = 0, worst_pixel = 0;
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) {
                const auto areas = pixel_areas(w, i, j);
                glm::dvec4 colour(0.0);
                double covered = 0;
                for (std::size_t k = 0; k < w.primitives.size(); ++k) {
                    std::vector<Poly> later;
                    for (std::size_t l = k + 1; l < w.primitives.size(); ++l)
                        later.push_back(poly_of(w.primitives[l]));
                    const double a = visible_area(
                        intersect(pixel_square(i, j), poly_of(w.primitives[k])), later);
                    worst_area = std::max(worst_area, std::abs(a - areas[k]));
                    colour += a * w.primitives[k].color;
                    covered += a;
                }
                colour += (1 - covered) * s.background;
                worst_pixel = std::max(worst_pixel, max_channel_diff(colour, image.at(i, j)));
            }
        INFO("seed " << seed << ": worst area " << worst_area << ", worst pixel " << worst_pixel);
        // Both sides are exact up to double rounding (measured worst 7e-15); the pixel check
        // goes through the float image (measured 3e-8); the required bound is 1e-5.
        CHECK(worst_area < 1e-9);
        CHECK(worst_pixel < 1e-5);
    }
}

TEST_CASE("independent: depth test on random interpenetrating triangles") {
    for (unsigned seed : {4u, 5u}) {
        Scene s = random_triangles(6, 6, 16, seed, 4.0);
        s.depth_test = true;
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> slope(-0.2, 0.2), level(-0.3, 0.3);
        for (auto& p : s.primitives) { // tilted planes that cut through each other
            const double a = slope(rng), b = slope(rng), c = level(rng);
            for (auto& v : p.vertices)
                v.z = a * (v.x - 3) + b * (v.y - 3) + c;
        }
        const WindowScene w = to_window(s);
        double worst = 0;
        for (int j = 0; j < 6; ++j)
            for (int i = 0; i < 6; ++i) {
                const auto areas = pixel_areas(w, i, j);
                for (std::size_t k = 0; k < w.primitives.size(); ++k) {
                    // Where triangle l beats k: l earlier wins ties (z_l <= z_k), later only
                    // when strictly nearer; the tie line has no area, so both are the
                    // half-plane (z_l - z_k)(x, y) <= 0, cut to triangle l.
                    const DepthPlane& pk = w.primitives[k].depth;
                    std::vector<Poly> winners;
                    for (std::size_t l = 0; l < w.primitives.size(); ++l) {
                        if (l == k) continue;
                        const DepthPlane& pl = w.primitives[l].depth;
                        const glm::dvec2 n(pl.a - pk.a, pl.b - pk.b);
                        Poly region = poly_of(w.primitives[l]);
                        region = n == glm::dvec2(0.0) ? (pl.c - pk.c < 0 ? region : Poly{})
                                                      : clip(region, n, pk.c - pl.c);
                        if (!region.empty()) winners.push_back(region);
                    }
                    const double a = visible_area(
                        intersect(pixel_square(i, j), poly_of(w.primitives[k])), winners);
                    worst = std::max(worst, std::abs(a - areas[k]));
                }
            }
        INFO("seed " << seed << ": worst " << worst);
        CHECK(worst < 1e-9); // exact both ways: double rounding only (measured 6e-15)
    }
}

namespace {

// The visible length of every primitive on the horizontal line y inside [x0, x0 + 1]:
// 1D painter's algorithm on the cross-section intervals.
void visible_lengths(const WindowScene& w, double x0, double y, std::vector<double>& out) {
    const std::size_t n = w.primitives.size();
    out.assign(n, 0.0);
    std::vector<std::pair<double, double>> iv(n, {0.0, 0.0});
    for (std::size_t k = 0; k < n; ++k) {
        const WindowPrimitive& p = w.primitives[k];
        double lo = INFINITY, hi = -INFINITY;
        if (p.shape == WindowPrimitive::Shape::Disc) {
            const double t = y - p.center.y;
            if (t * t < p.radius * p.radius) {
                const double h = std::sqrt(p.radius * p.radius - t * t);
                lo = p.center.x - h, hi = p.center.x + h;
            }
        } else {
            for (std::size_t e = 0; e < p.polygon.size(); ++e) {
                const auto& a = p.polygon[e];
                const auto& b = p.polygon[(e + 1) % p.polygon.size()];
                if ((a.y - y) * (b.y - y) > 0 || a.y == b.y) continue;
                const double x = a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y);
                lo = std::min(lo, x), hi = std::max(hi, x);
            }
        }
        iv[k] = {std::max(lo, x0), std::min(hi, x0 + 1)};
    }
    for (std::size_t k = 0; k < n; ++k) {
        // [lo, hi] minus the union of the later intervals
        std::vector<std::pair<double, double>> parts{iv[k]};
        for (std::size_t l = k + 1; l < n; ++l) {
            std::vector<std::pair<double, double>> next;
            for (auto [a, b] : parts) {
                const auto [c, d] = iv[l];
                if (d <= c || d <= a || c >= b) {
                    next.push_back({a, b});
                    continue;
                }
                if (c > a) next.push_back({a, c});
                if (d < b) next.push_back({d, b});
            }
            parts.swap(next);
        }
        for (auto [a, b] : parts)
            out[k] += std::max(0.0, b - a);
    }
}

// Adaptive Simpson on a vector-valued integrand: refine until every component agrees.
void simpson(const WindowScene& w, double x0, double ya, double yb, const std::vector<double>& fa,
             const std::vector<double>& fm, const std::vector<double>& fb, int depth,
             std::vector<double>& sum) {
    const double ym = 0.5 * (ya + yb), h = yb - ya;
    std::vector<double> fl, fr;
    visible_lengths(w, x0, 0.5 * (ya + ym), fl);
    visible_lengths(w, x0, 0.5 * (ym + yb), fr);
    double err = 0;
    for (std::size_t k = 0; k < fa.size(); ++k) {
        const double whole = h / 6 * (fa[k] + 4 * fm[k] + fb[k]);
        const double halves = h / 12 * (fa[k] + 4 * fl[k] + 2 * fm[k] + 4 * fr[k] + fb[k]);
        err = std::max(err, std::abs(halves - whole));
    }
    if (err < 1e-12 || depth > 40) {
        for (std::size_t k = 0; k < fa.size(); ++k)
            sum[k] += h / 12 * (fa[k] + 4 * fl[k] + 2 * fm[k] + 4 * fr[k] + fb[k]);
        return;
    }
    simpson(w, x0, ya, ym, fa, fl, fm, depth + 1, sum);
    simpson(w, x0, ym, yb, fm, fr, fb, depth + 1, sum);
}

std::vector<double> areas_by_1d_route(const WindowScene& w, int i, int j) {
    std::vector<double> sum(w.primitives.size(), 0.0);
    // 64 starting strips: no feature of these scenes (discs >= 0.2 px) slips between samples.
    constexpr int kStrips = 64;
    for (int s = 0; s < kStrips; ++s) {
        const double ya = j + double(s) / kStrips, yb = j + double(s + 1) / kStrips;
        std::vector<double> fa, fm, fb;
        visible_lengths(w, i, ya, fa);
        visible_lengths(w, i, 0.5 * (ya + yb), fm);
        visible_lengths(w, i, yb, fb);
        simpson(w, i, ya, yb, fa, fm, fb, 0, sum);
    }
    return sum;
}

} // namespace

TEST_CASE("independent: discs, lines and triangles by the 1D route") {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> ux(0, 6), us(0.4, 3.0), uc(0, 1);
    Scene s;
    s.width = s.height = 6;
    s.projection = {Projection::Kind::Ortho, 0, 6, 0, 6, -1, 1};
    for (int k = 0; k < 14; ++k) {
        Primitive p;
        p.color = {uc(rng), uc(rng), uc(rng), 1};
        if (k % 3 == 2) {
            p.type = PrimitiveType::Triangle;
            for (int v = 0; v < 3; ++v)
                p.vertices.push_back({ux(rng), ux(rng), 0});
        } else if (k % 3 == 1) {
            p.type = PrimitiveType::Line;
            p.vertices = {{ux(rng), ux(rng), 0}, {ux(rng), ux(rng), 0}};
            p.width = us(rng);
        } else {
            p.type = PrimitiveType::Point;
            p.vertices = {{ux(rng), ux(rng), 0}};
            p.size = us(rng);
        }
        s.primitives.push_back(p);
    }
    const WindowScene w = to_window(s);
    double worst = 0;
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 6; ++i) {
            const auto exact = pixel_areas(w, i, j);
            const auto other = areas_by_1d_route(w, i, j);
            for (std::size_t k = 0; k < other.size(); ++k)
                worst = std::max(worst, std::abs(exact[k] - other[k]));
        }
    INFO("worst " << worst);
    // Adaptive Simpson stops at an estimated 1e-12 per strip (64 strips, plus square-root
    // ends at disc tops that converge slowly): measured worst 8e-12. 1e-7 leaves margin for
    // the quadrature, not for the reference.
    CHECK(worst < 1e-7);
}
