// Internal to aa_reference: small geometric helpers on window-space primitives.
#pragma once

#include "core/errors.h"
#include "geometry/window.h"
#include "reference/reference.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace aa::ref {

// The window-space helpers shared with the GL side live in the geometry module
// (geometry/window.h); the integrators call them by their names here.
using geom::Bounds;
using geom::bounds_of;
using geom::clamp_index;
using geom::kDepthTie;
using geom::plane_through;
using geom::refuse_parts;
using geom::signed_area;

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

} // namespace aa::ref
