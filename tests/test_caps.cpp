// Line caps (Primitive::caps) in the reference: a square cap is the rectangle lengthened by
// width/2 at each end, a round cap the butt rectangle and two end discs (WindowPrimitive parts
// with `continues`), whose union every renderer must give.
#include "core/errors.h"
#include "reference/composite.h"
#include "reference/depth_order.h"
#include "reference/motion.h"
#include "reference/reference.h"
#include "reference/saturate.h"
#include "reference_test_support.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

using namespace aa;
using namespace aa::ref;
using namespace aa::ref::test;

namespace {

const glm::dvec4 kWhite{1, 1, 1, 1}, kBlue{0, 0, 1, 1};

// The analytic area of a capped line of width w and length L.
double capped_area(LineCap caps, double w, double L) {
    switch (caps) {
    case LineCap::Butt:
        return w * L;
    case LineCap::Square:
        return w * (L + w);
    case LineCap::Round:
        return w * L + std::numbers::pi * w * w / 4;
    }
    return 0;
}

// A white capped line about the centre of a size^2 window (off the pixel grid), at `degrees`.
Scene capped_line(LineCap caps, double degrees, double width, double length, int size,
                  double z0 = 0, double z1 = 0) {
    Scene s = pixel_scene(size, size);
    const double t = degrees * std::numbers::pi / 180;
    const glm::dvec2 c = glm::dvec2(size / 2) + glm::dvec2(0.3, -0.27),
                     d = 0.5 * length * glm::dvec2(std::cos(t), std::sin(t));
    Primitive p = line(c - d, c + d, width, kWhite);
    p.caps = caps;
    p.vertices[0].z = z0;
    p.vertices[1].z = z1;
    s.primitives.push_back(p);
    return s;
}

Footprint only_footprint(const Scene& s) {
    const auto prints = footprints(to_window(s), s, {.threads = 1});
    REQUIRE(prints.size() == 1);
    return prints[0];
}

const LineCap kCaps[] = {LineCap::Butt, LineCap::Square, LineCap::Round};

} // namespace

TEST_CASE("caps: to_window builds the capped shapes") {
    // Horizontal line (10, 20)-(30, 20), width 4: square caps reach x = 8 and 32; round caps
    // are the butt rectangle and two discs of radius 2 on the ends, at the ends' depths.
    Scene s = pixel_scene(40, 40);
    Primitive p = line({10, 20}, {30, 20}, 4, kWhite);
    p.vertices[1].z = -1; // window depth 0.5 at x = 10, 1 at x = 30
    p.caps = LineCap::Square;
    s.primitives = {p};
    WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    CHECK(w.primitives[0].polygon[0] == glm::dvec2(8, 18));
    CHECK(w.primitives[0].polygon[2] == glm::dvec2(32, 22));
    CHECK(w.primitives[0].segment_a == glm::dvec2(10, 20));
    CHECK(w.primitives[0].segment_b == glm::dvec2(30, 20));
    CHECK(w.primitives[0].line_width == 4);
    s.primitives[0].caps = LineCap::Round;
    w = to_window(s);
    REQUIRE(w.primitives.size() == 3);
    CHECK(!w.primitives[0].continues);
    CHECK(w.primitives[0].polygon[0] == glm::dvec2(10, 18));
    for (int k : {1, 2}) {
        const WindowPrimitive& d = w.primitives[k];
        CHECK(d.continues);
        CHECK(d.source == 0);
        CHECK(d.shape == WindowPrimitive::Shape::Disc);
        CHECK(d.radius == 2);
        CHECK(d.center == (k == 1 ? glm::dvec2(10, 20) : glm::dvec2(30, 20)));
        CHECK(d.depth.c == Approx(k == 1 ? 0.5 : 1.0).margin(1e-15));
    }
}

TEST_CASE("caps: an isolated line's summed exact coverage is the capped area") {
    // Sums of exact per-pixel areas (straight edges by the midpoint rule, arcs by the closed
    // antiderivative): double rounding of ~w L terms of O(1), measured under 1e-13 relative;
    // 1e-9 as the composite tests' bound for butt lines.
    for (LineCap caps : kCaps)
        for (double width : {0.5, 1.0, 2.5, 8.0, 16.0, 64.0})
            for (double deg : {0.0, 17.0, 45.0, 90.0, 133.0}) {
                const double L = 50;
                const Footprint f = only_footprint(capped_line(caps, deg, width, L, 256));
                const double area = capped_area(caps, width, L);
                INFO(cap_name(caps) << " width " << width << " angle " << deg);
                CHECK(std::abs(f.sum() - area) <= 1e-9 * area);
            }
}

TEST_CASE("caps: render_exact of a round-capped line is its union, painter and depth test") {
    // The line alone, white on a clear background: the image is its coverage. The footprint is
    // the union's area (the parts' visible areas summed); render_exact composites the parts by
    // colour. Both exact; the image is float: 6e-8 per pixel, 1e-6 leaves room.
    for (bool depth : {false, true})
        for (double width : {1.5, 7.0, 24.0}) {
            // A depth gradient along the line (window z 0.2 .. 0.8): the rectangle's plane and
            // the discs' constant depths cross inside the disc halves that overlap it.
            Scene s = capped_line(LineCap::Round, 31, width, 40, 96, 0.6, -0.6);
            s.depth_test = depth;
            const Footprint f = only_footprint(s);
            const ExactResult r = render_exact(s, {.threads = 1});
            double worst = 0, covered = 0;
            for (int j = 0; j < s.height; ++j)
                for (int i = 0; i < s.width; ++i) {
                    worst = std::max(worst, std::abs(double(r.image.at(i, j).r) - f.at(i, j)));
                    covered += r.image.at(i, j).a;
                }
            INFO("depth " << depth << " width " << width << " worst " << worst);
            CHECK(worst <= 1e-6);
            CHECK(covered == Approx(capped_area(LineCap::Round, width, 40)).epsilon(1e-6));
        }
}

TEST_CASE("caps: depth ties between a line's parts let no other primitive through") {
    // A round-capped line at window depth 0.5 and a blue square at the same depth. GL_LESS,
    // earlier wins ties: drawn after the line, the square shows only where the line's union
    // does not (every part wins its tie); drawn before, the square hides all of the line.
    const Scene lone = capped_line(LineCap::Round, 23, 6, 30, 64);
    const Footprint f = only_footprint(lone);
    Primitive a = triangle({0, 0}, {64, 0}, {64, 64}, kBlue),
              b = triangle({0, 0}, {64, 64}, {0, 64}, kBlue);
    for (bool square_first : {false, true}) {
        Scene s = lone;
        s.depth_test = true;
        if (square_first)
            s.primitives.insert(s.primitives.begin(), {a, b});
        else
            s.primitives.insert(s.primitives.end(), {a, b});
        const Image im = render_exact(s, {.threads = 1}).image;
        double worst = 0;
        for (int j = 0; j < s.height; ++j)
            for (int i = 0; i < s.width; ++i) {
                const double cov = square_first ? 0.0 : f.at(i, j);
                const glm::dvec4 want = cov * kWhite + (1 - cov) * kBlue;
                worst = std::max(worst, glm::length(glm::dvec4(im.at(i, j)) - want));
            }
        INFO("square first " << square_first << " worst " << worst);
        CHECK(worst <= 1e-6); // exact areas stored as float (as above)
    }
}

TEST_CASE("caps: filtered with the box filter is render_exact for round caps") {
    // render_filtered's box is render_exact's image (reference.h); the same engine, so float
    // storage is all that separates them (1e-6 as above).
    const Scene s = capped_line(LineCap::Round, 61, 5, 20, 48, 0.3, -0.2);
    const Image box = render_filtered(s, Filter::box(), {.threads = 1});
    const Image exact = render_exact(s, {.threads = 1}).image;
    double worst = 0;
    for (std::size_t k = 0; k < box.rgba.size(); ++k)
        worst = std::max(worst, double(std::abs(box.rgba[k] - exact.rgba[k])));
    CHECK(worst <= 1e-6);
}

TEST_CASE("caps: emulation of a round-capped line converges to the exact image") {
    // An N x N grid of samples per pixel: the capsule is convex, so each sample column meets it
    // in one interval and counts within one sample of N times its length (the straight-edge
    // argument of the emulation tests: 1/N per pixel); the arcs add the midpoint-rule error of
    // each column's strip. Measured worst: 0.074 at N = 4, 0.0066 at N = 16 (width 5, both
    // depth modes); bound 1.25 / N (0.31, 0.078).
    const Scene s = capped_line(LineCap::Round, 37, 5, 20, 40);
    const Image exact = render_exact(s, {.threads = 1}).image;
    double rms_prev = INFINITY;
    for (int N : {4, 16}) {
        std::vector<Sample> grid;
        for (int a = 0; a < N; ++a)
            for (int b = 0; b < N; ++b)
                grid.push_back({{(b + 0.5) / N, (a + 0.5) / N}, 1.0 / (N * N), 0});
        EmulateOptions o;
        o.subpixel_bits = 0;
        o.threads = 1;
        for (bool depth : {false, true}) {
            Scene t = s;
            t.depth_test = depth;
            const Image emu = render_emulated(t, grid, o);
            double worst = 0, sq = 0;
            for (std::size_t k = 0; k < emu.rgba.size(); ++k) {
                const double d = std::abs(emu.rgba[k] - exact.rgba[k]);
                worst = std::max(worst, d);
                sq += d * d;
            }
            const double rms = std::sqrt(sq / double(emu.rgba.size()));
            INFO("N " << N << " depth " << depth << " worst " << worst << " rms " << rms);
            CHECK(worst <= 1.25 / N);
            CHECK(worst > 0); // not vacuous
            if (!depth) {
                CHECK(rms < rms_prev);
                rms_prev = rms;
            }
        }
    }
}

TEST_CASE("caps: one footprint per source; beam energy follows the cap") {
    // Beam model: the spot swept along the segment lengthened by beam_extension, so its summed
    // intensity is the cap's area up to the pixel-centre sampling ripple (beam_ripple_bound:
    // under 1e-3 relative for widths >= 2, composite.h) and the cut at 7 sigma (2.6e-12).
    for (LineCap caps : kCaps)
        for (double width : {2.0, 6.0}) {
            const Scene s = capped_line(caps, 29, width, 40, 128);
            const auto prints =
                footprints(to_window(s), s, {.model = LineModel::Beam, .threads = 1});
            REQUIRE(prints.size() == 1);
            const double area = capped_area(caps, width, 40);
            INFO(cap_name(caps) << " width " << width << " sum " << prints[0].sum());
            CHECK(std::abs(prints[0].sum() - area) <= 1e-3 * area);
        }
}

TEST_CASE("caps: composite_footprints is render_composited's second half") {
    Scene s = capped_line(LineCap::Round, 12, 3, 30, 64);
    Primitive q = line({5, 50}, {50, 8}, 2, {1, 0.5, 0, 0.7});
    q.caps = LineCap::Square;
    s.primitives.push_back(q);
    s.primitives.push_back(point({40, 40}, 5, {0, 1, 0, 0.5}));
    for (Blend mode : {Blend::Over, Blend::Add}) {
        const CompositeOptions o{.reverse = true, .threads = 1};
        const CompositeResult a = render_composited(s, mode, o);
        const CompositeResult b = composite_footprints(s, footprints(to_window(s), s, o), mode, o);
        CHECK(a.image.rgba == b.image.rgba);
        CHECK(a.edge_mask == b.edge_mask);
        CHECK(a.overlap_mask == b.overlap_mask);
    }
    // A footprint that does not fit the scene is bad input, not a crash.
    std::vector<Footprint> bad = footprints(to_window(s), s);
    bad[0].source = 7;
    CHECK_THROWS_AS(composite_footprints(s, bad, Blend::Over), BadInput);
    bad = footprints(to_window(s), s);
    bad[1].x0 = s.width - 1;
    CHECK_THROWS_AS(composite_footprints(s, bad, Blend::Over), BadInput);
}

TEST_CASE("caps: models that blend or sort single shapes refuse round caps") {
    const Scene s = capped_line(LineCap::Round, 12, 3, 30, 64);
    CHECK_THROWS_AS(render_saturate(s), Unavailable);
    CHECK_THROWS_AS(front_to_back_order(to_window(s)), Unavailable);
    // Square caps are one rectangle: accepted.
    const Scene q = capped_line(LineCap::Square, 12, 3, 30, 64);
    CHECK_NOTHROW(render_saturate(q));
}

TEST_CASE("caps: a moving round-capped line keeps its area over the shutter") {
    // to_window builds the parts at every time sample, so the shutter-averaged image of a line
    // moving inside the window holds its area at every slab: the sum is the capped area
    // (float image: 1e-6 relative, as above).
    Scene s = capped_line(LineCap::Round, 20, 6, 24, 64);
    s.primitives[0].motion_translate = {9.5, -4.25, 0};
    const ExactResult r =
        render_exact_over_shutter(s, ShutterWeights::box(), {.threads = 1, .slabs = 16});
    double sum = 0;
    for (int j = 0; j < s.height; ++j)
        for (int i = 0; i < s.width; ++i)
            sum += r.image.at(i, j).a;
    CHECK(sum == Approx(capped_area(LineCap::Round, 6, 24)).epsilon(1e-6));
    // Blurred: some pixel is neither empty nor full although the line is 6 px wide.
    CHECK(std::count(r.edge_mask.begin(), r.edge_mask.end(), 1) > 100);
}

TEST_CASE("caps: to_window keeps each line's parts together, in scene order, any thread count") {
    // Over several of to_window's 256-primitive chunks: every disc part follows its own line.
    Scene s = pixel_scene(64, 64);
    for (int k = 0; k < 700; ++k) {
        Primitive p = line({1 + k % 60, 2 + k % 50}, {3 + k % 57, 9 + k % 41}, 1 + k % 5, kWhite);
        p.caps = k % 3 == 0 ? LineCap::Round : k % 3 == 1 ? LineCap::Square : LineCap::Butt;
        s.primitives.push_back(p);
    }
    const WindowScene one = to_window(s, {0, 0}, 0, 1), all = to_window(s, {0, 0}, 0, 0);
    REQUIRE(one.primitives.size() == 700 + 2 * 234); // 234 round-capped lines: two discs each
    REQUIRE(all.primitives.size() == one.primitives.size());
    std::size_t expect = 0;
    for (std::size_t k = 0; k < one.primitives.size(); ++k) {
        const WindowPrimitive& w = one.primitives[k];
        INFO("part " << k);
        if (w.continues) {
            REQUIRE(w.source == one.primitives[k - 1].source);
        } else {
            REQUIRE(w.source == expect++);
        }
        REQUIRE(all.primitives[k].source == w.source);
        REQUIRE(all.primitives[k].center == w.center);
        REQUIRE(all.primitives[k].polygon == w.polygon);
    }
}
