// Brush textures (reference/brush.h): every level holds the shape's exact box-filtered coverage,
// so its sum is the shape's area in texels, each level is the 2 x 2 mean of the one above, and
// the brushes are as symmetric as their shapes; the line-end brush's last column is the line's
// exact cross-section.
#include "core/errors.h"
#include "reference/brush.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

using namespace aa;
using namespace aa::ref;

namespace {

// Texels hold floats (render_exact's image): a sum of n^2 of them is exact to ~1e-7 relative
// per texel; 1e-5 of the area leaves room for n = 256 (65536 terms).
constexpr double kSumTolerance = 1e-5;

double texels_per_unit2(int n) {
    return 0.25 * n * n; // one brush unit is n / 2 texels
}

} // namespace

TEST_CASE("brush: each shape's texture sums to its area, at every level", "[brush]") {
    for (BrushShape shape :
         {BrushShape::Disc, BrushShape::Square, BrushShape::Star, BrushShape::Ring}) {
        for (int n : {8, 64, 256}) {
            const auto levels = brush_levels(shape, false, LineCap::Butt, n, true, 1);
            REQUIRE(levels.size() == std::size_t(std::log2(n)) + 1);
            for (const BrushLevel& l : levels) {
                const double want = shape_area(shape) * texels_per_unit2(l.size);
                INFO(brush_name(shape) << " n " << n << " level size " << l.size);
                CHECK(std::abs(l.sum() - want) <= kSumTolerance * want + 1e-6);
            }
        }
    }
}

TEST_CASE("brush: a level is the 2 x 2 mean of the level above (box filters nest)", "[brush]") {
    for (BrushShape shape : {BrushShape::Disc, BrushShape::Star}) {
        const auto levels = brush_levels(shape, false, LineCap::Butt, 32, true, 1);
        for (std::size_t k = 1; k < levels.size(); ++k) {
            const BrushLevel &fine = levels[k - 1], &coarse = levels[k];
            double worst = 0;
            for (int j = 0; j < coarse.size; ++j)
                for (int i = 0; i < coarse.size; ++i) {
                    const double mean =
                        0.25 * (fine.at(2 * i, 2 * j) + fine.at(2 * i + 1, 2 * j) +
                                fine.at(2 * i, 2 * j + 1) + fine.at(2 * i + 1, 2 * j + 1));
                    worst = std::max(worst, std::abs(mean - coarse.at(i, j)));
                }
            INFO(brush_name(shape) << " level " << k);
            CHECK(worst <= 1e-6); // float texels (render_exact's image)
        }
    }
}

TEST_CASE("brush: the disc is symmetric under mirrors and 90-degree turns", "[brush]") {
    for (BrushShape shape :
         {BrushShape::Disc, BrushShape::Gaussian, BrushShape::Square, BrushShape::Ring}) {
        const BrushLevel l = brush_levels(shape, false, LineCap::Butt, 16, false, 1)[0];
        const int n = l.size;
        double worst = 0;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double v = l.at(i, j);
                worst = std::max({worst, std::abs(v - l.at(n - 1 - i, j)),
                                  std::abs(v - l.at(i, n - 1 - j)), std::abs(v - l.at(j, i))});
            }
        INFO(brush_name(shape));
        CHECK(worst <= 1e-6);
    }
    // The star has one mirror, about the vertical axis (its top point is up).
    const BrushLevel star = brush_levels(BrushShape::Star, false, LineCap::Butt, 16, false, 1)[0];
    double worst = 0, turned = 0;
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
            worst = std::max(worst, double(std::abs(star.at(i, j) - star.at(15 - i, j))));
            turned = std::max(turned, double(std::abs(star.at(i, j) - star.at(j, i))));
        }
    CHECK(worst <= 1e-6);
    CHECK(turned > 0.1); // and is not symmetric under a quarter turn: the test can tell
}

TEST_CASE("brush: line ends hold the band and the cap, the last column the cross-section",
          "[brush]") {
    // In brush units the band is 1 wide, the texture covers u in [0, 1] of it; a square cap adds
    // 1/2 x 1, a round one a half disc of radius 1/2 (pi / 8).
    const double extra[] = {0.0, 0.5, std::numbers::pi / 8};
    for (int c = 0; c < 3; ++c) {
        const int n = 64;
        const auto levels = brush_levels(BrushShape::Disc, true, LineCap(c), n, true, 1);
        for (const BrushLevel& l : levels) {
            if (l.size < 4) continue; // the band's edges fall inside texels below 4
            const double want = (1.0 + extra[c]) * texels_per_unit2(l.size);
            INFO(cap_name(LineCap(c)) << " level size " << l.size);
            CHECK(std::abs(l.sum() - want) <= kSumTolerance * want);
            // The band |v| <= 1/2 is rows [n/4, 3n/4): the last column is 1 there, 0 elsewhere.
            for (int j = 0; j < l.size; ++j) {
                const bool inside = j >= l.size / 4 && j < 3 * l.size / 4;
                CHECK(l.at(l.size - 1, j) == Approx(inside ? 1.0 : 0.0).margin(1e-6));
            }
        }
    }
}

TEST_CASE("brush: the Gaussian brush keeps the disc's area", "[brush]") {
    // The Gaussian-filtered disc sampled at texel centres: its sum differs from the area by the
    // lattice ripple of the filtered edge. Measured at most 2e-4 relative (n 16-128); 1e-3.
    for (int n : {16, 64, 128}) {
        const BrushLevel l =
            brush_levels(BrushShape::Gaussian, false, LineCap::Butt, n, false, 1)[0];
        const double want = std::numbers::pi / 4 * texels_per_unit2(n);
        INFO("n " << n << " sum " << l.sum() << " area " << want);
        CHECK(std::abs(l.sum() / want - 1) <= 1e-3);
    }
}

TEST_CASE("brush: the exact coverage of a shaped point sums to its area", "[brush]") {
    for (BrushShape shape :
         {BrushShape::Disc, BrushShape::Square, BrushShape::Star, BrushShape::Ring})
        for (double size : {0.5, 3.0, 17.3}) {
            const ShapeCoverage c = point_shape_coverage(shape, {20.37, 21.81}, size, 64, 64);
            double sum = 0;
            for (double v : c.coverage)
                sum += v;
            const double want = shape_area(shape) * size * size;
            INFO(brush_name(shape) << " size " << size);
            CHECK(std::abs(sum - want) <= kSumTolerance * want + 1e-7);
        }
}

TEST_CASE("brush: a supersampled brush keeps the area and the symmetry", "[brush]") {
    // Filtered with a box of 2 x 2 texels: the box's shifts by whole texels tile the plane
    // twice over at half height, so the texel sum is still the area exactly.
    for (int n : {16, 64}) {
        const BrushLevel l =
            brush_levels(BrushShape::Disc, false, LineCap::Butt, n, false, 1, 2)[0];
        const double want = std::numbers::pi / 4 * texels_per_unit2(n);
        INFO("n " << n);
        CHECK(std::abs(l.sum() - want) <= kSumTolerance * want);
        double worst = 0;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                worst = std::max(worst, double(std::abs(l.at(i, j) - l.at(j, n - 1 - i))));
        CHECK(worst <= 1e-6);
    }
    // And it is softer than the texel-box brush: its rim spreads over twice the texels.
    const BrushLevel a = brush_levels(BrushShape::Disc, false, LineCap::Butt, 32, false, 1, 1)[0];
    const BrushLevel b = brush_levels(BrushShape::Disc, false, LineCap::Butt, 32, false, 1, 2)[0];
    int partial_a = 0, partial_b = 0;
    for (std::size_t k = 0; k < a.alpha.size(); ++k) {
        partial_a += a.alpha[k] > 1e-6 && a.alpha[k] < 1 - 1e-6;
        partial_b += b.alpha[k] > 1e-6 && b.alpha[k] < 1 - 1e-6;
    }
    CHECK(partial_b > partial_a * 3 / 2);
    CHECK_THROWS_AS(brush_levels(BrushShape::Disc, false, LineCap::Butt, 16, false, 1, 3),
                    BadInput);
}

TEST_CASE("brush: sizes that cannot be built are refused", "[brush]") {
    CHECK_THROWS_AS(brush_levels(BrushShape::Disc, false, LineCap::Butt, 48, true), BadInput);
    CHECK_THROWS_AS(brush_levels(BrushShape::Disc, false, LineCap::Butt, 1, false), BadInput);
    CHECK(brush_levels(BrushShape::Disc, false, LineCap::Butt, 48, false).size() == 1);
    BrushShape b;
    CHECK_FALSE(brush_from_name("brush", b));
    REQUIRE(brush_from_name("ring", b));
    CHECK(b == BrushShape::Ring);
}
