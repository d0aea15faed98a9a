// The reference under motion (common/reference/motion.h and Primitive::at_time in to_window):
// rotation in window space, shutter weights, the time samples, and the time-integrated exact
// image with its quadrature error.
#include "core/errors.h"
#include "reference/motion.h"
#include "reference/reference.h"
#include "reference_test_support.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace aa;
using namespace aa::ref;
using namespace aa::ref::test;

namespace {

const glm::dvec4 kWhite{1, 1, 1, 1};

// An s x s square of two triangles centred at c, in pixel units.
std::vector<Primitive> square(glm::dvec2 c, double s, glm::dvec4 colour = kWhite) {
    const double h = 0.5 * s;
    return {triangle(c + glm::dvec2(-h, -h), c + glm::dvec2(h, -h), c + glm::dvec2(h, h), colour),
            triangle(c + glm::dvec2(-h, -h), c + glm::dvec2(h, h), c + glm::dvec2(-h, h), colour)};
}

double channel_sum(const Image& im, int c) {
    double s = 0;
    for (std::size_t i = c; i < im.rgba.size(); i += 4)
        s += im.rgba[i];
    return s;
}

double max_abs(const Image& a, const Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i)
        m = std::max(m, double(std::abs(a.rgba[i] - b.rgba[i])));
    return m;
}

double rmse(const Image& a, const Image& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.rgba.size(); i += 4) {
        const double d = a.rgba[i] - b.rgba[i];
        s += d * d;
    }
    return std::sqrt(s / double(a.rgba.size() / 4));
}

// The centroid in x of channel 0 (the image's "centre of light").
double centroid_x(const Image& im) {
    double s = 0, sx = 0;
    for (int j = 0; j < im.height; ++j)
        for (int i = 0; i < im.width; ++i) {
            s += im.at(i, j).r;
            sx += (i + 0.5) * im.at(i, j).r;
        }
    return sx / s;
}

// Two test scenes of the kind the sample blurs: a square moving 12 px right, and a 4-spoke
// wheel turning 60 degrees about its hub.
Scene translating() {
    Scene s = pixel_scene(32, 16);
    s.primitives = square({8, 8}, 6);
    for (auto& p : s.primitives)
        p.motion_translate = {12, 0, 0};
    return s;
}

Scene turning() {
    Scene s = pixel_scene(32, 32);
    for (int k = 0; k < 4; ++k) {
        const double a = k * M_PI / 2, b = a + 0.25;
        Primitive spoke = triangle({16, 16}, {16 + 14 * std::cos(a), 16 + 14 * std::sin(a)},
                                   {16 + 14 * std::cos(b), 16 + 14 * std::sin(b)}, kWhite);
        spoke.motion_rotate = {{16, 16, 0}, {0, 0, 1}, 60};
        s.primitives.push_back(spoke);
    }
    return s;
}

} // namespace

TEST_CASE("motion: to_window turns vertices about the centre before translating them") {
    // A 4 x 4 square turned 90 degrees about its own centre covers itself again; at 45 degrees
    // it is a diamond of the same area. Moved 8 px right as well, it lands on the square 8 px
    // further.
    Scene s = pixel_scene(32, 16);
    s.primitives = square({8, 8}, 4);
    for (auto& p : s.primitives)
        p.motion_rotate = {{8, 8, 0}, {0, 0, 1}, 90};
    const Image start = render_exact(s, {1, 0.0}).image;
    const Image end = render_exact(s, {1, 1.0}).image;
    const Image diamond = render_exact(s, {1, 0.5}).image;
    // sin/cos of 90 degrees in double: the corners move by ~1e-15 px.
    CHECK(max_abs(start, end) < 1e-6);
    CHECK(channel_sum(diamond, 0) == Approx(16.0).epsilon(1e-6)); // area kept (float pixels)
    CHECK(max_abs(start, diamond) > 0.2);                         // but not the same pixels
    // The diamond's corner at 45 degrees: the right corner lies at x = 8 + 2 sqrt(2) = 10.83.
    CHECK(diamond.at(10, 7).r > 0.0f);
    CHECK(diamond.at(11, 7).r == 0.0f);
    Scene moved = s;
    for (auto& p : moved.primitives)
        p.motion_translate = {8, 0, 0};
    Scene shifted = pixel_scene(32, 16);
    shifted.primitives = square({16, 8}, 4);
    CHECK(max_abs(render_exact(moved, {1, 1.0}).image, render_exact(shifted).image) < 1e-6);
}

TEST_CASE("shutter weights: each density integrates to 1, with the book's slopes") {
    for (const ShutterWeights& w :
         {ShutterWeights::box(), ShutterWeights::accelerate(), ShutterWeights::decelerate(),
          ShutterWeights::parse("1,2,0,1", "--w")}) {
        INFO(w.name());
        CHECK(w.integral(0, 1) == Approx(1.0).epsilon(1e-15));
        CHECK(w.integral(0, 0.3) + w.integral(0.3, 1) == Approx(1.0).epsilon(1e-15));
        const auto samples = shutter_samples(7, w);
        double sum = 0;
        for (const auto& s : samples)
            sum += s.weight;
        CHECK(sum == Approx(1.0).epsilon(1e-15));
        CHECK(samples.front().time == 0.5 / 7);
        CHECK(samples.back().time == 6.5 / 7);
        CHECK(samples[3].position == glm::dvec2(0.5, 0.5)); // the pixel centre by default
    }
    // Decreasing weights (the object seems to accelerate) and increasing ones, exactly the
    // linear density at the sample times.
    const auto acc = shutter_samples(4, ShutterWeights::accelerate());
    const auto dec = shutter_samples(4, ShutterWeights::decelerate());
    for (int k = 0; k < 4; ++k) {
        CHECK(acc[k].weight == Approx(2 * (1 - acc[k].time) / 4).epsilon(1e-14));
        CHECK(dec[k].weight == Approx(2 * dec[k].time / 4).epsilon(1e-14));
        if (k) CHECK(acc[k].weight < acc[k - 1].weight);
        if (k) CHECK(dec[k].weight > dec[k - 1].weight);
    }
    const auto box = shutter_samples(4, ShutterWeights::box());
    for (const auto& s : box)
        CHECK(s.weight == 0.25);
    // A list of N is N slabs: N samples weigh list[k] / sum.
    const auto list = shutter_samples(4, ShutterWeights::parse("1,2,0,1", "--w"));
    CHECK(list[1].weight == Approx(0.5).epsilon(1e-15));
    CHECK(list[2].weight == 0.0);
    // Positions, one per time sample.
    const glm::dvec2 at[] = {{0.1, 0.2}, {0.9, 0.8}};
    CHECK(shutter_samples(2, ShutterWeights::box(), at)[1].position == at[1]);
}

TEST_CASE("shutter weights: bad input is one line naming the flag") {
    auto message = [](auto f) -> std::string {
        try {
            f();
        } catch (const BadInput& e) {
            return e.what();
        }
        return "";
    };
    using Catch::Matchers::Contains;
    // A density: every weight >= 0 and not all zero.
    CHECK_THAT(message([] { ShutterWeights::parse("1,-1", "--time-weights"); }),
               Contains("--time-weights") && Contains("weight 2 is negative"));
    CHECK_THAT(message([] { ShutterWeights::parse("1,-0.5", "--time-weights"); }),
               Contains("negative"));
    CHECK_THAT(message([] { ShutterWeights::parse("-1,-1", "--time-weights"); }),
               Contains("weight 1 is negative"));
    CHECK_THAT(message([] { ShutterWeights::parse("0,0,0", "--time-weights"); }),
               Contains("every weight is zero"));
    CHECK_THAT(message([] { ShutterWeights::parse("1,1e999", "--time-weights"); }),
               Contains("finite"));
    CHECK_THAT(message([] { ShutterWeights::parse("nan,1", "--time-weights"); }),
               Contains("finite"));
    CHECK_THAT(message([] { ShutterWeights::parse("fast", "--time-weights"); }),
               Contains("--time-weights") && Contains("fast"));
    CHECK_THAT(message([] { ShutterWeights::parse("1,,2", "--time-weights"); }),
               Contains("--time-weights"));
    CHECK_THAT(message([] { ShutterWeights::parse("1,2,", "--time-weights"); }), Contains("comma"));
    CHECK_THAT(message([] { ShutterWeights::parse("", "--time-weights"); }),
               Contains("--time-weights"));
    CHECK_THAT(message([] { shutter_samples(0, ShutterWeights::box()); }), Contains("at least 1"));
    CHECK_THAT(message([] { shutter_samples(-3, ShutterWeights::box()); }), Contains("-3"));
    CHECK_THAT(message([] {
                   const glm::dvec2 one[] = {{0.5, 0.5}};
                   shutter_samples(2, ShutterWeights::box(), one);
               }),
               Contains("positions"));
    CHECK_THAT(message([] {
                   render_exact_over_shutter(translating(), ShutterWeights::box(), {1, 0});
               }),
               Contains("slab"));
}

TEST_CASE("time-integrated exact image: a moving edge against its closed form") {
    // A 2-px-wide bar over the whole height moving 4 px right: pixel i's integrated coverage
    // is the integral over t of |[4t, 4t + 2] n [i, i + 1]|, piecewise quadratic in closed
    // form: F(x) = integral over t of clamp(x - 4t...) is done here by exact antiderivatives
    // of the overlap (a trapezoid in (t, x)), numerically with 10^5 midpoint steps whose error
    // is below 1e-9.
    Scene s = pixel_scene(8, 1);
    s.primitives = {triangle({0, -1}, {2, -1}, {2, 2}, kWhite),
                    triangle({0, -1}, {2, 2}, {0, 2}, kWhite)};
    for (auto& p : s.primitives)
        p.motion_translate = {4, 0, 0};
    const Image im = render_exact_over_shutter(s, ShutterWeights::box(), {1, 1024}).image;
    for (int i = 0; i < 8; ++i) {
        double want = 0;
        constexpr int kSteps = 100000;
        for (int k = 0; k < kSteps; ++k) {
            const double t = (k + 0.5) / kSteps;
            want += std::max(0.0, std::min(4 * t + 2, i + 1.0) - std::max(4 * t, double(i)));
        }
        want /= kSteps;
        INFO("pixel " << i);
        // 1024 slabs: the coverage is piecewise linear in t with kinks at 1/4 steps, which
        // midpoint slabs of 1/1024 straddle exactly, so only float storage (6e-8) is left.
        CHECK(im.at(i, 0).r == Approx(want).margin(1e-6));
    }
    CHECK(im.at(0, 0).r == Approx(1.0 / 8).margin(1e-6)); // the bar leaves pixel 0 at t = 1/4
}

TEST_CASE("time-integrated exact image: the quadrature's error against a finer one") {
    // The statement in motion.h: measured 1.6e-4 (square) and 2.9e-4 (wheel) at 64 slabs
    // against 1024, so 5e-4 is demanded; the error is second order (halving the slab width
    // divides it by 4.0 measured; at least 2.5 demanded, first order would give 2).
    for (const Scene& s : {translating(), turning()}) {
        const auto w = ShutterWeights::box();
        const Image fine = render_exact_over_shutter(s, w, {0, 1024}).image;
        const double e16 = max_abs(render_exact_over_shutter(s, w, {0, 16}).image, fine);
        const double e32 = max_abs(render_exact_over_shutter(s, w, {0, 32}).image, fine);
        const double e64 = max_abs(render_exact_over_shutter(s, w, {0, 64}).image, fine);
        INFO("max error 16, 32, 64 slabs: " << e16 << ", " << e32 << ", " << e64);
        CHECK(e64 < 5e-4);
        CHECK(e16 / e32 > 2.5);
        CHECK(e32 / e64 > 2.5);
    }
}

TEST_CASE("time-integrated exact image: weights move the blur's centre of light") {
    // The square's centre moves from x = 8 to 20; the centre of light of the blurred image is
    // 8 + 12 E[t]: E[t] = 1/2 (box), 1/3 (accelerate: decreasing weights), 2/3 (decelerate).
    // The midpoint rule integrates w(t) x(t), a quadratic, with error 12/(12 * 64^2) = 2.4e-4.
    const Scene s = translating();
    CHECK(centroid_x(render_exact_over_shutter(s, ShutterWeights::box()).image) ==
          Approx(14.0).margin(5e-4));
    CHECK(centroid_x(render_exact_over_shutter(s, ShutterWeights::accelerate()).image) ==
          Approx(12.0).margin(5e-4));
    CHECK(centroid_x(render_exact_over_shutter(s, ShutterWeights::decelerate()).image) ==
          Approx(16.0).margin(5e-4));
}

TEST_CASE("time-integrated exact image: a still scene is render_exact, the blur marks edges") {
    Scene still = translating();
    for (auto& p : still.primitives)
        p.motion_translate = glm::dvec3(0.0);
    const ExactResult a = render_exact_over_shutter(still, ShutterWeights::accelerate());
    const ExactResult b = render_exact(still);
    CHECK(a.image.rgba == b.image.rgba);
    CHECK(a.edge_mask == b.edge_mask);
    // Moving: every pixel the square sweeps (rows 5..10, columns 5..22) is marked.
    const ExactResult m = render_exact_over_shutter(translating(), ShutterWeights::box());
    CHECK(m.edge_mask[std::size_t(8) * 32 + 14] == 1);
    CHECK(m.edge_mask[std::size_t(8) * 32 + 2] == 0);
}

TEST_CASE("emulated time samples converge to the time-integrated image as N grows") {
    // The technique's N time samples at pixel centres, against the integral: the trail is
    // N copies, so the error falls with N. Measured RMSE (translating, turning) at N = 1, 4,
    // 16: 0.17 / 0.030 / 0.0064 and 0.25 / 0.046 / 0.020; demanded only that each is smaller.
    EmulateOptions o;
    o.threads = 0;
    for (const Scene& s : {translating(), turning()}) {
        const Image exact = render_exact_over_shutter(s, ShutterWeights::box()).image;
        double err[3];
        int n[3] = {1, 4, 16};
        for (int k = 0; k < 3; ++k)
            err[k] =
                rmse(render_emulated(s, shutter_samples(n[k], ShutterWeights::box()), o), exact);
        INFO("rmse N = 1, 4, 16: " << err[0] << ", " << err[1] << ", " << err[2]);
        CHECK(err[0] > err[1]);
        CHECK(err[1] > err[2]);
    }
}

TEST_CASE("shutter_scene: a later, shorter shutter continues the same motion") {
    Scene s = turning();
    for (auto& p : s.primitives)
        p.motion_translate = {3, -1, 0};
    s.primitives.push_back(triangle({1, 1}, {4, 1}, {1, 4}, kWhite)); // still: left alone
    const Scene later = shutter_scene(s, 2.0, 0.25);                  // [2, 2.25] of s
    for (std::size_t k = 0; k < s.primitives.size(); ++k) {
        const Primitive &p = s.primitives[k], &q = later.primitives[k];
        for (std::size_t i = 0; i < p.vertices.size(); ++i)
            for (double u : {0.0, 0.4, 1.0}) {
                const glm::dvec3 a = p.at_time(p.vertices[i], 2.0 + 0.25 * u);
                const glm::dvec3 b = q.at_time(q.vertices[i], u);
                INFO("primitive " << k << " vertex " << i << " u " << u);
                CHECK(glm::length(a - b) < 1e-12);
            }
    }
    CHECK(later.primitives.back().vertices == s.primitives.back().vertices);
    CHECK_FALSE(later.primitives.back().moves());
    CHECK_THROWS_AS(shutter_scene(s, 0.0, 0.0), BadInput);
    CHECK_THROWS_AS(shutter_scene(s, NAN, 1.0), BadInput);
}

TEST_CASE("motion: shutter weights near the largest double normalise without overflow") {
    // 1e308 + 1e308 overflows a plain sum; the density depends on the ratios alone.
    const ShutterWeights huge = ShutterWeights::parse("1e308,1e308", "--time-weights");
    const ShutterWeights ones = ShutterWeights::parse("1,1", "--time-weights");
    REQUIRE(huge.steps().size() == 2);
    CHECK(huge.steps() == ones.steps());
    CHECK(huge.integral(0, 0.5) == Approx(0.5).margin(1e-15));
    const ShutterWeights skewed = ShutterWeights::parse("1.5e308,0.5e308", "--time-weights");
    CHECK(skewed.integral(0, 0.5) == Approx(0.75).margin(1e-15));
}
