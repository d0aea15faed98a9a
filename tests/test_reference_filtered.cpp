// render_filtered: weighted area sampling with tent and Gaussian filters.
#include "reference/reference.h"
#include "reference_test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

using namespace aa;
using namespace aa::ref;
using namespace aa::ref::test;

namespace {

void add_rect(Scene& s, glm::dvec2 lo, glm::dvec2 hi, glm::dvec4 color = kRed) {
    s.primitives.push_back(triangle(lo, {hi.x, lo.y}, hi, color));
    s.primitives.push_back(triangle(lo, hi, {lo.x, hi.y}, color));
}

// The filter's 1D weight of [a, b] seen from centre c, normalised, by midpoint sums of eval1
// over the exact limits (error ~ f'' h^2 / 24 ~ 1e-9; not using filter_integral1).
double weight_1d(const Filter& f, double c, double a, double b) {
    auto integral = [&](double lo, double hi) {
        if (!(hi > lo)) return 0.0;
        constexpr int n = 20000;
        double sum = 0;
        for (int k = 0; k < n; ++k)
            sum += f.eval1(lo + (hi - lo) * (k + 0.5) / n - c);
        return sum * (hi - lo) / n;
    };
    return integral(std::max(a, c - f.radius), std::min(b, c + f.radius)) /
           integral(c - f.radius, c + f.radius);
}

Scene random_scene(int w, int h, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(-2, w + 2), uc(0, 1), us(0.5, 4);
    Scene s = pixel_scene(w, h);
    s.background = {0.2, 0.3, 0.4, 1};
    for (int k = 0; k < 12; ++k) {
        const glm::dvec4 c{uc(rng), uc(rng), uc(rng), 1};
        if (k % 3 == 0) {
            Primitive p;
            p.type = PrimitiveType::Point;
            p.vertices = {{ux(rng), ux(rng), 0}};
            p.size = us(rng);
            p.color = c;
            s.primitives.push_back(p);
        } else {
            s.primitives.push_back(
                triangle({ux(rng), ux(rng)}, {ux(rng), ux(rng)}, {ux(rng), ux(rng)}, c));
        }
    }
    return s;
}

double max_diff(const Image& a, const Image& b) {
    double worst = 0;
    for (std::size_t k = 0; k < a.rgba.size(); ++k)
        worst = std::max(worst, double(std::abs(a.rgba[k] - b.rgba[k])));
    return worst;
}

} // namespace

TEST_CASE("filtered: the box filter is render_exact") {
    const Scene s = random_scene(16, 12, 1);
    const Image exact = render_exact(s).image;
    const Image box = render_filtered(s, Filter::box());
    CHECK(std::memcmp(exact.rgba.data(), box.rgba.data(), exact.rgba.size() * sizeof(float)) == 0);
}

TEST_CASE("filtered: filter_integral1 is the antiderivative of eval1") {
    for (const Filter& f : {Filter::box(), Filter::tent(), Filter::tent(1.5), Filter::gaussian()}) {
        for (double d : {-2.0, -0.7, -0.1, 0.0, 0.3, 0.9, 1.4, 3.0}) {
            // Midpoint sum of eval1 over [-r, d]: error ~ f'' h^2, h = 1e-5.
            const double lo = -f.radius, hi = std::clamp(d, -f.radius, f.radius);
            const int n = 100000;
            double sum = 0;
            for (int k = 0; k < n; ++k)
                sum += f.eval1(lo + (hi - lo) * (k + 0.5) / n);
            sum *= (hi - lo) / n;
            INFO(f.name() << " d = " << d);
            CHECK(filter_integral1(f, d) == Approx(sum).margin(1e-8));
        }
    }
}

TEST_CASE("filtered: axis-aligned rectangles against the separable closed form") {
    // A rectangle's filtered value is the product of its x and y 1D weights.
    Scene s = pixel_scene(10, 10);
    const glm::dvec2 lo(2.3, 3.1), hi(6.6, 7.45);
    add_rect(s, lo, hi);
    for (const Filter& f : {Filter::tent(), Filter::gaussian(), Filter::tent(1.5)}) {
        const Image im = render_filtered(s, f);
        double worst = 0;
        for (int j = 0; j < 10; ++j)
            for (int i = 0; i < 10; ++i) {
                const double expected =
                    weight_1d(f, i + 0.5, lo.x, hi.x) * weight_1d(f, j + 0.5, lo.y, hi.y);
                worst = std::max(worst, std::abs(im.at(i, j).r - expected));
            }
        INFO(f.name() << " radius " << f.radius << ": worst " << worst);
        // The midpoint sums above are good to ~1e-9; the image is float (6e-8).
        CHECK(worst < 1e-6);
    }
}

TEST_CASE("filtered: a slanted half-plane against its 1D convolution") {
    // Tent over a half-plane x cos t + y sin t <= c: by separability, the filtered value is a
    // 1D integral over the filter's x of (tent(x) * mass of the y-profile below the line).
    const Filter tent = Filter::tent();
    auto expected = [&](glm::dvec2 centre, double t, double c) {
        const glm::dvec2 n(std::cos(t), std::sin(t));
        constexpr int m = 20000;
        double sum = 0, all = 0;
        for (int k = 0; k < m; ++k) {
            const double dx = -1 + 2.0 * (k + 0.5) / m, wx = tent.eval1(dx);
            // y-profile mass where n.y * (centre.y + dy) <= c - n.x * (centre.x + dx)
            const double bound = (c - n.x * (centre.x + dx)) / n.y - centre.y;
            const double below = filter_integral1(tent, std::clamp(bound, -1.0, 1.0));
            sum += wx * (n.y > 0 ? below : filter_integral1(tent, 1.0) - below);
            all += wx * filter_integral1(tent, 1.0);
        }
        return sum / all;
    };
    for (double t : {0.3, 1.1, 2.0, 4.4}) {
        const double c = 4.2 * std::cos(t) + 3.9 * std::sin(t); // through (4.2, 3.9)
        const glm::dvec2 n(std::cos(t), std::sin(t)), d(-n.y, n.x), p(4.2, 3.9);
        Scene s = pixel_scene(8, 8);
        // Interior on the -n side: the triangle's third vertex far along -n.
        s.primitives.push_back(triangle(p - 100.0 * d, p + 100.0 * d, p - 100.0 * n));
        const Image im = render_filtered(s, tent);
        double worst = 0;
        for (int j = 2; j < 6; ++j)
            for (int i = 2; i < 6; ++i)
                worst =
                    std::max(worst, std::abs(im.at(i, j).r - expected({i + 0.5, j + 0.5}, t, c)));
        INFO("t = " << t << ": worst " << worst);
        // The 1D midpoint sum over a kinked integrand: error ~1e-8 with 2e4 points.
        CHECK(worst < 1e-6);
    }
}

TEST_CASE("filtered: quadrature with 8 points agrees with 16 (the stated error bound)") {
    const Scene s = random_scene(12, 12, 3); // triangles and discs
    for (const Filter& f : {Filter::tent(), Filter::gaussian()}) {
        const Image a = render_filtered(s, f, {1, 0.0, 8});
        const Image b = render_filtered(s, f, {1, 0.0, 16});
        INFO(f.name() << ": " << max_diff(a, b));
        // filtered.cpp's measured bound at 8 points is 3e-13 per weighted integral; what this
        // can see is the float image's rounding (6e-8).
        CHECK(max_diff(a, b) < 1e-7);
        // 2 points are exact for tents over polygons only; the discs then err (measured 4e-4
        // per integral): the comparison above is able to fail.
        const Image c = render_filtered(s, f, {1, 0.0, 2});
        CHECK(max_diff(b, c) > 1e-6);
        CHECK(max_diff(b, c) < 1e-2);
    }
}

TEST_CASE("filtered: complementary half-planes sum to one, a covered window stays flat") {
    Scene s = pixel_scene(9, 7);
    const glm::dvec2 p(4.1, 3.3), d = glm::normalize(glm::dvec2(1, 0.37)), n(-d.y, d.x);
    s.primitives.push_back(triangle(p - 100.0 * d, p + 100.0 * d, p + 100.0 * n, kRed));
    s.primitives.push_back(triangle(p + 100.0 * d, p - 100.0 * d, p - 100.0 * n, kGreen));
    for (const Filter& f : {Filter::tent(), Filter::gaussian()}) {
        const Image im = render_filtered(s, f, {2, 0.0, 8});
        for (int j = 0; j < 7; ++j)
            for (int i = 0; i < 9; ++i) {
                CHECK(im.at(i, j).r + im.at(i, j).g == Approx(1.0f).margin(1e-6));
                CHECK(im.at(i, j).a == Approx(1.0f).margin(1e-6));
            }
    }
    Scene flat = pixel_scene(5, 5);
    add_rect(flat, {-10, -10}, {20, 20}, {0.25, 0.5, 0.75, 1});
    const Image im = render_filtered(flat, Filter::gaussian());
    for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 5; ++i)
            CHECK(im.at(i, j) == glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
}

TEST_CASE("filtered: the scene outside the window is seen by the border pixels") {
    // A rectangle just left of the window: box sees nothing, the tent sees its half-pixel
    // margin: pixel 0's tent spans [-0.5, 1.5], and [-0.5, 0] holds weight 0.125 of 1.
    Scene s = pixel_scene(4, 4);
    add_rect(s, {-3, -3}, {0, 7});
    CHECK(render_filtered(s, Filter::box()).at(0, 2).r == 0.0f);
    CHECK(render_filtered(s, Filter::tent()).at(0, 2).r == Approx(0.125).margin(1e-7));
}

TEST_CASE("filtered: bit-identical for 1 and 2 threads") {
    const Scene s = random_scene(20, 40, 4); // more than one 32-row chunk
    const Image a = render_filtered(s, Filter::gaussian(), {1, 0.0, 8});
    const Image b = render_filtered(s, Filter::gaussian(), {2, 0.0, 8});
    CHECK(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0);
}
