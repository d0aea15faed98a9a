// The cosine grating of reference/procedural.h: its closed-form pixel average against
// quadrature, and the point-sampled image against direct evaluation.
#include "reference/procedural.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

using namespace aa;
using namespace aa::ref;

namespace {

// Midpoint rule on an n x n grid over pixel (i, j): error about |f''| / (24 n^2) per axis.
double midpoint(const Grating& g, int i, int j, int n) {
    double sum = 0.0;
    for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a)
            sum += g.value({i + (a + 0.5) / n, j + (b + 0.5) / n});
    return sum / (double(n) * n);
}

} // namespace

TEST_CASE("grating: the closed-form pixel average is the integral of the grating") {
    // Periods from far below the pixel (1.3 px: aliases) to far above it, several angles.
    for (double period : {1.3, 2.0, 3.7, 16.0})
        for (double angle : {0.0, 17.0, 30.0, 45.0, 90.0}) {
            const Grating g = Grating::stripes(period, angle, 0.4);
            // |f''| <= 0.5 |k|^2; at 1.3 px |k|^2 = 23.4, so 256^2 points leave < 1e-5 (the
            // analytic bound 0.5 * 23.4 / (24 * 256^2) = 7.4e-6, both axes together).
            for (int j : {0, 3, 17})
                for (int i : {0, 5, 40})
                    REQUIRE(std::abs(g.pixel_average(i, j) - midpoint(g, i, j, 256)) < 1e-5);
        }
}

TEST_CASE("grating: 256 samples per pixel estimate the average to about 2e-3 at 1.3 px") {
    // What a 16 x 16 supersampled CPU reference would have been worth: its error against the
    // closed form, measured over 40 x 40 pixels (the bound 0.5 * 23.4 / (24 * 256) = 1.9e-3).
    const Grating g = Grating::stripes(1.3, 30.0);
    double worst = 0.0;
    for (int j = 0; j < 40; ++j)
        for (int i = 0; i < 40; ++i)
            worst = std::max(worst, std::abs(g.pixel_average(i, j) - midpoint(g, i, j, 16)));
    CHECK(worst > 1e-4); // a real error, not a coincidence of the grid
    REQUIRE(worst < 1.9e-3);
}

TEST_CASE("grating: the average of a fine grating over a pixel is nearly flat, its centre "
          "value is not") {
    // The book's point in numbers: at a 1.3 px period one sample per pixel swings over the
    // whole [0, 1] range while the true pixel values stay within 0.5 +- 0.5 |sinc sinc|.
    const Grating g = Grating::stripes(1.3, 30.0);
    const double amp =
        0.5 * std::abs(std::sin(g.k.x / 2) / (g.k.x / 2) * std::sin(g.k.y / 2) / (g.k.y / 2));
    const Image exact = render_grating(g, 64, 64);
    const std::vector<glm::dvec2> centre{{0.5, 0.5}};
    const Image shaded = render_grating_sampled(g, 64, 64, centre, false);
    double lo = 1, hi = 0, slo = 1, shi = 0;
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
            lo = std::min(lo, double(exact.at(i, j).r)),
            hi = std::max(hi, double(exact.at(i, j).r));
            slo = std::min(slo, double(shaded.at(i, j).r));
            shi = std::max(shi, double(shaded.at(i, j).r));
            REQUIRE(shaded.at(i, j).r == Approx(g.value({i + 0.5, j + 0.5})).margin(1e-7));
        }
    REQUIRE(hi - lo <= 2 * amp + 1e-6);
    REQUIRE(shi - slo > 0.95);
}

TEST_CASE("grating: sampled image with quantisation rounds each sample before averaging") {
    const Grating g = Grating::stripes(2.0, 0.0, 0.3);
    const std::vector<glm::dvec2> two{{0.25, 0.5}, {0.75, 0.5}};
    const Image img = render_grating_sampled(g, 4, 1, two, true);
    for (int i = 0; i < 4; ++i) {
        const double want = (quantize8(float(g.value({i + 0.25, 0.5}))) +
                             quantize8(float(g.value({i + 0.75, 0.5})))) /
                            2.0;
        REQUIRE(img.at(i, 0).r == Approx(want).margin(1e-7));
    }
}
