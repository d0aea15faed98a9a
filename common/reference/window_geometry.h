// Internal to aa_reference: small geometric helpers on window-space primitives.
#pragma once

#include "core/errors.h"
#include "reference/reference.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace aa::ref {

// Depth differences up to this count as ties (the earlier primitive wins, as GL_LESS lets it):
// primitives in one plane get depth planes that differ by rounding (~1e-16 relative), which
// must not decide who shows. A depth buffer resolves 2^-24 ~ 6e-8 at best.
inline constexpr double kDepthTie = 1e-12;

// Signed area, positive for counter-clockwise (y up).
double signed_area(const std::vector<glm::dvec3>& poly);
double signed_area(const std::vector<glm::dvec2>& poly);
// The depth plane through coplanar window vertices (x, y, z).
DepthPlane plane_through(const std::vector<glm::dvec3>& poly);

// The horizontal cross-section [L, R] of a convex polygon at height y, for y within its
// y-range. Each edge spanning y contributes its x there (both ends for a horizontal edge).
inline std::pair<double, double> cross_section(std::span<const glm::dvec2> poly, double y) {
    double lo = INFINITY, hi = -INFINITY;
    const std::size_t n = poly.size();
    for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec2& p = poly[k];
        const glm::dvec2& q = poly[(k + 1) % n];
        if ((y < p.y && y < q.y) || (y > p.y && y > q.y)) continue;
        if (p.y == q.y) {
            lo = std::min({lo, p.x, q.x});
            hi = std::max({hi, p.x, q.x});
            continue;
        }
        double x = p.x + (y - p.y) * ((q.x - p.x) / (q.y - p.y));
        x = std::clamp(x, std::min(p.x, q.x), std::max(p.x, q.x));
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
    return {lo, hi};
}

// Half the width of a disc's cross-section at vertical distance t from the centre.
inline double disc_half_width(double radius, double t) {
    return std::sqrt(std::max(0.0, radius * radius - t * t));
}

// Axis-aligned bounds of a window primitive.
struct Bounds {
    double xmin, xmax, ymin, ymax;
};

inline Bounds bounds_of(const WindowPrimitive& p) {
    if (p.shape == WindowPrimitive::Shape::Disc)
        return {p.center.x - p.radius, p.center.x + p.radius, p.center.y - p.radius,
                p.center.y + p.radius};
    Bounds b{INFINITY, -INFINITY, INFINITY, -INFINITY};
    for (const auto& v : p.polygon) {
        b.xmin = std::min(b.xmin, v.x);
        b.xmax = std::max(b.xmax, v.x);
        b.ymin = std::min(b.ymin, v.y);
        b.ymax = std::max(b.ymax, v.y);
    }
    return b;
}

// For models that treat each window primitive as one shape of its own (the saturate blend of
// each primitive's own area, the front-to-back sort): a round-capped line is a union of parts
// (WindowPrimitive::continues), which such a model would blend or sort apart, double-counting
// where the parts overlap. Throws Unavailable naming the model and the line.
inline void refuse_parts(const WindowScene& scene, const char* model) {
    for (const WindowPrimitive& w : scene.primitives)
        if (w.continues)
            throw Unavailable(std::string(model) + ": primitives[" + std::to_string(w.source) +
                              "] has round caps (a union of a rectangle and two discs), which " +
                              "this model cannot treat as one shape");
}

// A double pixel coordinate as an int index, clamped to [lo, hi] first (coordinates of huge or
// nearly degenerate primitives can be far outside int range).
inline int clamp_index(double v, int lo, int hi) {
    if (!(v >= lo)) return lo; // also catches NaN
    if (v > hi) return hi;
    return static_cast<int>(v);
}

} // namespace aa::ref
