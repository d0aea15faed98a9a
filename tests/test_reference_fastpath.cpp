// The exact reference's polygon-clipping path (Coverage::few_polygons: inclusion-exclusion for
// up to kFewPolygons partial polygons, the cut uncovered region up to kManyPolygons) against its
// general slab sweep (Coverage::integrate) on random scenes: both are exact, so they must agree
// to rounding.
#include "reference/coverage.h"
#include "reference/reference.h"
#include "reference_test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

namespace aa::ref {
namespace {

using test::pixel_scene;

// Random triangles on a small window: sizes from a fraction of a pixel to several pixels,
// vertices sometimes on quarter-pixel positions (shared with pixel sides and with other
// triangles), some quads split in two (shared edges), each vertex its own depth (so depth
// planes cross inside pixels) or one depth per triangle. `size`: the window's side; radii grow
// with it.
Scene random_scene(std::mt19937& rng, bool depth, bool vertex_z, int triangles = 40,
                   int size = 12) {
    Scene s = pixel_scene(size, size);
    s.depth_test = depth;
    std::uniform_real_distribution<double> u(0, 1);
    auto coord = [&](double c, double r) {
        const double v = c + r * (2 * u(rng) - 1);
        return u(rng) < 0.3 ? std::round(v * 4) / 4 : v;
    };
    for (int t = 0; t < triangles; ++t) {
        const double r = 0.3 + 5 * size / 12.0 * u(rng) * u(rng);
        const double cx = size * u(rng), cy = size * u(rng), z = 2 * u(rng) - 1;
        auto vz = [&] { return vertex_z ? 2 * u(rng) - 1 : z; };
        const glm::dvec4 colour(u(rng), u(rng), u(rng), 1);
        glm::dvec3 a(coord(cx, r), coord(cy, r), vz()), b(coord(cx, r), coord(cy, r), vz()),
            c(coord(cx, r), coord(cy, r), vz());
        s.primitives.push_back(build::triangle(a, b, c, colour));
        if (u(rng) < 0.25) { // the other half of the quad a, b, c, d: edge a-c shared
            const glm::dvec3 d = a + c - b;
            s.primitives.push_back(build::triangle(a, c, d, colour));
        }
    }
    return s;
}

// Every pixel that visible() integrates without the slab sweep, compared with the sweep over
// the same candidates. Counts the pixels per branch of few_polygons: `few` (2..kFewPolygons
// candidates) and `many` (more), and `swept` (visible() used the sweep itself).
struct FastPathCounts {
    int few = 0, many = 0, swept = 0, most = 0; // most: the largest candidate count compared
    double worst = 0;
};

void compare_with_sweep(std::mt19937& rng, int trials, int triangles, FastPathCounts& n) {
    for (int trial = 0; trial < trials; ++trial) {
        const bool depth = trial % 3 != 0, vertex_z = trial % 2 == 0;
        const WindowScene w = to_window(random_scene(rng, depth, vertex_z, triangles));
        const detail::Coverage coverage(w, 0, w.width, 0, w.height);
        detail::RowScratch rs;
        detail::PixelScratch ps;
        detail::VisibleParts parts;
        std::vector<double> general;
        for (int j = 0; j < w.height; ++j) {
            coverage.classify_row(j, rs);
            for (int i = 0; i < w.width; ++i) {
                if (coverage.sole_cover(i, rs) != coverage.kNeedsWork) continue;
                coverage.visible(i, j, rs, nullptr, ps, parts);
                const std::vector<int> prims(parts.who.begin(), parts.who.end() - 1);
                if (parts.slow || prims.size() < 2) { // the sweep itself, or the one-edge path
                    n.swept += parts.slow;
                    continue;
                }
                ++(int(prims.size()) > detail::kFewPolygons ? n.many : n.few);
                n.most = std::max(n.most, int(prims.size()));
                coverage.integrate(i, j, prims, nullptr, ps, general);
                REQUIRE(general.size() == parts.values.size());
                for (std::size_t k = 0; k < general.size(); ++k) {
                    INFO("trial " << trial << " pixel (" << i << ", " << j << ") part " << k);
                    // Both exact: the difference is rounding of O(1) sums, ~1e-16; 1e-9 is the
                    // edge-pixel tolerance of exact.cpp, far above it.
                    CHECK(std::abs(parts.values[k] - general[k]) < 1e-9);
                    n.worst = std::max(n.worst, std::abs(parts.values[k] - general[k]));
                }
            }
        }
    }
}

TEST_CASE("few_polygons: the clipping path equals the slab sweep on random scenes",
          "[reference][exact]") {
    std::mt19937 rng(2024);
    FastPathCounts n;
    compare_with_sweep(rng, 60, 40, n);
    INFO("few " << n.few << " many " << n.many << " swept " << n.swept << " worst " << n.worst);
    // Both paths must be exercised, or the comparison says nothing (measured on these seeds:
    // 2346 pixels clipped by inclusion-exclusion, 472 by cutting, 754 swept; worst difference
    // 7.8e-16).
    CHECK(n.few > 500);
    CHECK(n.swept > 20);
}

TEST_CASE("few_polygons: many overlapping polygons, the cut region equals the slab sweep",
          "[reference][exact]") {
    // 300 triangles on 12 x 12 pixels: most pixels that need work have more than
    // kFewPolygons partial ones, up to a few dozen.
    std::mt19937 rng(99);
    FastPathCounts n;
    compare_with_sweep(rng, 12, 300, n);
    WARN("many_polygons pixels " << n.many << " (at most " << n.most << " polygons), few "
                                 << n.few << ", swept " << n.swept << ", worst " << n.worst);
    // The branch must be exercised, far past kFewPolygons (measured on this seed: 1018
    // pixels, up to 25 polygons, worst difference 1.7e-15; thresholds about a third and half).
    CHECK(n.many > 300);
    CHECK(n.most > 12);
}

} // namespace
} // namespace aa::ref

namespace aa::ref {
namespace {

// The row classification (classify_row: span fills for pixels one primitive covers alone, the
// one-edge path, the pruning of hidden primitives) against the slab sweep over EVERY primitive
// whose bounding box meets the pixel: the per-primitive visible areas must agree everywhere.
// The last trials use a 28-pixel window, where many triangles are taller than the 8 rows up to
// which the constructor stores a primitive's spans per row (taller ones are spanned row by row
// from 8-row bands, and the two lists are merged in painter's order), and cross band borders.
TEST_CASE("classify_row and visible() equal the slab sweep over all primitives",
          "[reference][exact]") {
    std::mt19937 rng(77);
    int sole = 0, worked = 0;
    double worst = 0;
    int tall = 0; // primitives of those trials touching more than 8 rows
    for (int trial = 0; trial < 32; ++trial) {
        const bool depth = trial % 2 == 1, vertex_z = trial % 4 == 3;
        const int size = trial < 24 ? 12 : 28;
        const WindowScene w = to_window(random_scene(rng, depth, vertex_z, 40, size));
        if (size > 12)
            for (const auto& prim : w.primitives) {
                const geom::Bounds b = geom::bounds_of(prim);
                tall += std::ceil(b.ymax) - std::floor(b.ymin) > 8;
            }
        const detail::Coverage coverage(w, 0, w.width, 0, w.height);
        detail::RowScratch rs;
        detail::PixelScratch ps;
        detail::VisibleParts parts;
        std::vector<double> general;
        const int n = int(w.primitives.size());
        for (int j = 0; j < w.height; ++j) {
            coverage.classify_row(j, rs);
            for (int i = 0; i < w.width; ++i) {
                std::vector<int> all; // ascending, as integrate() wants
                for (int p = 0; p < n; ++p) {
                    const geom::Bounds b = geom::bounds_of(w.primitives[p]);
                    if (b.xmax > i && b.xmin < i + 1 && b.ymax > j && b.ymin < j + 1)
                        all.push_back(p);
                }
                coverage.integrate(i, j, all, nullptr, ps, general);
                std::vector<double> expected(std::size_t(n) + 1, 0.0), got = expected;
                for (std::size_t k = 0; k < all.size(); ++k)
                    expected[std::size_t(all[k])] = general[k];
                expected[std::size_t(n)] = general[all.size()];
                const int s = coverage.sole_cover(i, rs);
                if (s != coverage.kNeedsWork) {
                    ++sole;
                    got[s < 0 ? std::size_t(n) : std::size_t(s)] = 1.0;
                } else {
                    ++worked;
                    coverage.visible(i, j, rs, nullptr, ps, parts);
                    for (std::size_t k = 0; k < parts.who.size(); ++k)
                        got[parts.who[k] < 0 ? std::size_t(n) : std::size_t(parts.who[k])] +=
                            parts.values[k];
                }
                for (int p = 0; p <= n; ++p) {
                    INFO("trial " << trial << " pixel (" << i << ", " << j << ") primitive " << p);
                    // Both exact: the same 1e-9 as above (rounding is ~1e-16).
                    CHECK(std::abs(got[std::size_t(p)] - expected[std::size_t(p)]) < 1e-9);
                    worst = std::max(worst, std::abs(got[std::size_t(p)] - expected[std::size_t(p)]));
                }
            }
        }
    }
    INFO("sole " << sole << " worked " << worked << " worst " << worst << " tall " << tall);
    // Both kinds of pixel must occur, and tall primitives (measured on these seeds: 4944
    // span-filled pixels, 4784 integrated ones, 48 tall primitives; worst difference 2.9e-15).
    CHECK(sole > 300);
    CHECK(worked > 300);
    CHECK(tall > 20);
}

} // namespace
} // namespace aa::ref
