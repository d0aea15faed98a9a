// render_composited and the beam model (reference/composite.h): conservation, symmetry, the
// blend modes' order (in)dependence, and where compositing parts from the visible-area image.
#include "reference/composite.h"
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

const glm::dvec4 kWhite{1, 1, 1, 1}, kBlue{0, 0, 1, 1};

// The footprint of the scene's only primitive.
Footprint only_footprint(const Scene& s, LineModel model = LineModel::Area) {
    const auto prints = footprints(to_window(s), s, {.model = model, .threads = 1});
    REQUIRE(prints.size() == 1);
    return prints[0];
}

// A line about the window's centre at `degrees`, `length` long, fully inside a size^2 window.
Scene centred_line(double degrees, double width, double length = 40, int size = 64) {
    Scene s = pixel_scene(size, size);
    const double t = degrees * std::numbers::pi / 180;
    const glm::dvec2 c = glm::dvec2(size / 2) + glm::dvec2(0.3, -0.3),
                     d = 0.5 * length * glm::dvec2(std::cos(t), std::sin(t));
    s.primitives.push_back(line(c - d, c + d, width, kWhite));
    return s;
}

bool same_bytes(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height &&
           std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0;
}

Scene random_lines(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(2, 46), uc(0, 1), uw(0.5, 8);
    Scene s = pixel_scene(48, 48);
    s.background = {0.05, 0.1, 0.2, 1};
    for (int k = 0; k < n; ++k) {
        const glm::dvec4 col{uc(rng), uc(rng), uc(rng), 0.3 + 0.7 * uc(rng)};
        if (k % 4 == 3)
            s.primitives.push_back(point({u(rng), u(rng)}, uw(rng), col));
        else
            s.primitives.push_back(line({u(rng), u(rng)}, {u(rng), u(rng)}, uw(rng), col));
    }
    return s;
}

} // namespace

TEST_CASE("composite: an isolated line's summed coverage is width x length") {
    // Exact areas summed over ~ width x length pixels of O(1) terms: double rounding ~1e-13;
    // 1e-9 is the required bound.
    for (double width : {0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 8.0})
        for (double deg = 0; deg <= 90; deg += 5) {
            const Footprint f = only_footprint(centred_line(deg, width));
            INFO("width " << width << " angle " << deg);
            CHECK(std::abs(f.sum() - width * 40) < 1e-9);
        }
}

TEST_CASE("composite: a point's summed coverage is its disc's area") {
    for (double size : {0.5, 1.0, 2.5, 4.0, 8.0}) {
        Scene s = pixel_scene(32, 32);
        s.primitives.push_back(point({15.37, 16.81}, size, kWhite));
        const double area = std::numbers::pi * size * size / 4;
        INFO("size " << size);
        // Arc integrals in closed form: double rounding (1e-9 as for lines).
        CHECK(std::abs(only_footprint(s).sum() - area) < 1e-9);
    }
}

TEST_CASE("composite: the composited image of one line carries its coverage as alpha") {
    // White over a clear background: red = alpha of the fragment = coverage, so the image's red
    // sums to width x length too, up to the image's float storage (2^-24 relative per pixel).
    Scene s = centred_line(23, 2.5);
    const Image im = render_composited(s, Blend::Over, {.threads = 1}).image;
    double red = 0;
    for (int j = 0; j < im.height; ++j)
        for (int i = 0; i < im.width; ++i)
            red += im.at(i, j).r;
    CHECK(std::abs(red - 2.5 * 40) < 1e-4);
    // One primitive over the background: its own coverage IS its visible area, so the
    // composite's colour equals render_exact's (to float storage). Its alpha channel does not:
    // GL blends alpha with the same factors, a x a + (1 - a) x 0 = a^2.
    const Image exact = render_exact(s, {.threads = 1}).image;
    for (int j = 0; j < im.height; ++j)
        for (int i = 0; i < im.width; ++i) {
            const glm::vec4 c = im.at(i, j), e = exact.at(i, j);
            REQUIRE(glm::length(glm::vec3(c) - glm::vec3(e)) < 1e-6f);
            REQUIRE(std::abs(c.a - e.a * e.a) < 1e-6f);
        }
}

TEST_CASE("composite: footprints are symmetric under mirroring and swapping the endpoints") {
    // Mirror x -> 64 - x of a line at angle t is the line at 180 - t mirrored: coverage at
    // (i, j) equals the mirrored line's at (63 - i, j). Endpoint order does not matter.
    for (double deg : {0.0, 17.0, 45.0, 71.0}) {
        const Scene s = centred_line(deg, 3.3);
        Scene mirrored = s, swapped = s;
        for (auto& v : mirrored.primitives[0].vertices)
            v.x = 64 - v.x;
        std::swap(swapped.primitives[0].vertices[0], swapped.primitives[0].vertices[1]);
        const Footprint f = only_footprint(s), m = only_footprint(mirrored),
                        w = only_footprint(swapped);
        double worst_mirror = 0, worst_swap = 0;
        for (int j = 0; j < 64; ++j)
            for (int i = 0; i < 64; ++i) {
                worst_mirror = std::max(worst_mirror, std::abs(f.at(i, j) - m.at(63 - i, j)));
                worst_swap = std::max(worst_swap, std::abs(f.at(i, j) - w.at(i, j)));
            }
        INFO("angle " << deg);
        // Independent roundings of the same areas: 1e-12 (observed ~1e-15).
        CHECK(worst_mirror < 1e-12);
        CHECK(worst_swap < 1e-12);
    }
}

TEST_CASE("composite: add is independent of the draw order, bit for bit; over is not") {
    const Scene s = random_lines(40, 7);
    Scene shuffled = s;
    std::mt19937 rng(3);
    std::shuffle(shuffled.primitives.begin(), shuffled.primitives.end(), rng);
    const Image add = render_composited(s, Blend::Add).image;
    CHECK(same_bytes(add, render_composited(s, Blend::Add, {.reverse = true}).image));
    CHECK(same_bytes(add, render_composited(shuffled, Blend::Add).image));
    const Image over = render_composited(s, Blend::Over).image;
    const Image over_rev = render_composited(s, Blend::Over, {.reverse = true}).image;
    double worst = 0;
    for (std::size_t k = 0; k < over.rgba.size(); ++k)
        worst = std::max(worst, double(std::abs(over.rgba[k] - over_rev.rgba[k])));
    // 40 lines of alpha 0.3..1 in 48^2 cross many times: the order shows by far more than an
    // 8-bit step.
    CHECK(worst > 0.1);
}

TEST_CASE("composite: over at a crossing shows the later line; add sums and clamps") {
    // Two 4-px lines crossing at (16, 16): pixel (15, 15) lies inside both. Over: the later
    // colour; add: red + blue.
    Scene s = pixel_scene(32, 32);
    s.primitives.push_back(line({2, 16}, {30, 16}, 4, kRed));
    s.primitives.push_back(line({16, 2}, {16, 30}, 4, kBlue));
    const glm::vec4 over = render_composited(s, Blend::Over).image.at(15, 15);
    const glm::vec4 rev = render_composited(s, Blend::Over, {.reverse = true}).image.at(15, 15);
    const glm::vec4 add = render_composited(s, Blend::Add).image.at(15, 15);
    CHECK(over == glm::vec4(0, 0, 1, 1));
    CHECK(rev == glm::vec4(1, 0, 0, 1));
    CHECK(add == glm::vec4(1, 0, 1, 1)); // alpha 1 + 1 clamped to 1
    const CompositeResult r = render_composited(s, Blend::Over);
    CHECK(r.overlap_mask[15 * 32 + 15] == 1);
    CHECK(r.overlap_mask[16 * 32 + 4] == 0); // on the red line only
}

TEST_CASE("composite: over leaks the background through a shared edge (book 10.6)") {
    // Two triangles of one colour tile a square: render_exact shows the colour on the
    // diagonal; compositing with over gives a1 + (1 - a1) a2 = 1 - a1 (1 - a1) < 1 there.
    Scene s = pixel_scene(8, 8);
    s.primitives.push_back(triangle({1, 1}, {7, 1}, {7, 7}, kWhite));
    s.primitives.push_back(triangle({1, 1}, {7, 7}, {1, 7}, kWhite));
    const Image composited = render_composited(s, Blend::Over).image;
    const Image exact = render_exact(s).image;
    // Pixel (3, 3) is cut by the diagonal in half: a1 = a2 = 1/2, so 3/4.
    CHECK(exact.at(3, 3).r == Approx(1.0).margin(1e-6));
    CHECK(composited.at(3, 3).r == Approx(0.75).margin(1e-6));
    CHECK(composited.at(5, 2).r == Approx(1.0).margin(1e-6)); // inside one triangle
}

TEST_CASE("composite: opaque triangles first; under the depth test they hide lines behind") {
    // A square triangle pair at z = 0.5 (nearer than z = 0 in glOrtho(.., -1, 1)); a line at
    // z = 0 across it is hidden where the square is, one at z = 0.9 is not.
    Scene s = pixel_scene(32, 32);
    s.depth_test = true;
    auto at_z = [](Primitive p, double z) {
        for (auto& v : p.vertices)
            v.z = z;
        return p;
    };
    s.primitives.push_back(at_z(triangle({8, 8}, {24, 8}, {24, 24}, kGreen), 0.5));
    s.primitives.push_back(at_z(triangle({8, 8}, {24, 24}, {8, 24}, kGreen), 0.5));
    s.primitives.push_back(at_z(line({2, 12}, {30, 12}, 2, kRed), 0.0));
    s.primitives.push_back(at_z(line({2, 20}, {30, 20}, 2, kBlue), 0.9));
    const CompositeResult r =
        render_composited(s, Blend::Over, {.opaque_triangles = true, .threads = 1});
    CHECK(r.image.at(16, 11) == glm::vec4(0, 1, 0, 1)); // red line hidden by the square
    CHECK(r.image.at(4, 11) == glm::vec4(1, 0, 0, 1));  // red line outside the square
    CHECK(r.image.at(16, 19) == glm::vec4(0, 0, 1, 1)); // blue line in front
    const auto prints = footprints(to_window(s), s, {.opaque_triangles = true, .threads = 1});
    REQUIRE(prints.size() == 2);
    CHECK(std::abs(prints[0].sum() - 2 * (28 - 16)) < 1e-9); // 16 px of 28 hidden
    CHECK(std::abs(prints[1].sum() - 2 * 28) < 1e-9);
    // Without the depth test the lines are drawn after the triangles: on top everywhere.
    s.depth_test = false;
    const Image painter = render_composited(s, Blend::Over, {.opaque_triangles = true}).image;
    CHECK(painter.at(16, 11) == glm::vec4(1, 0, 0, 1));
}

TEST_CASE("beam: the profile across a line integrates to the width; the ends to the length") {
    // Trapezoid rule at 1e-3 px over +-10 sigma of a smooth function: error << 1e-9.
    for (double width : {0.5, 1.0, 3.0, 8.0}) {
        const glm::dvec2 a{0, 0}, b{100, 0};
        double across = 0;
        const double h = 1e-3;
        for (double y = -30; y <= 30; y += h)
            across += h * beam_line({50, y}, a, b, width);
        INFO("width " << width);
        CHECK(std::abs(across - width) < 1e-9);
        // Symmetric about the line and about the segment's middle.
        CHECK(beam_line({37, 0.8}, a, b, width) == Approx(beam_line({37, -0.8}, a, b, width)));
        CHECK(beam_line({3, 0.3}, a, b, width) == Approx(beam_line({97, 0.3}, a, b, width)));
    }
}

TEST_CASE("beam: pixel-centre sums conserve width x length up to the sampling ripple") {
    for (double width : {0.5, 1.0, 2.0, 4.0, 8.0})
        for (double deg : {0.0, 10.0, 45.0, 80.0}) {
            // 128^2: the 7-sigma reach of an 8-px beam (16 px) stays inside the window.
            const Footprint f = only_footprint(centred_line(deg, width, 40, 128), LineModel::Beam);
            const double expected = width * 40;
            // Poisson summation across the line and along it (the ends): at most the ripple
            // bound each, relative; plus the 7-sigma cut (2.6e-12).
            const double bound = 2 * beam_ripple_bound(beam_sigma_line(width)) + 1e-9;
            INFO("width " << width << " angle " << deg << " sum " << f.sum());
            CHECK(std::abs(f.sum() - expected) <= bound * expected);
        }
    // Wide beams (sigma >= 1.2 px) sample without ripple: conservation to 1e-9 relative.
    const Footprint wide = only_footprint(centred_line(33, 4, 40, 128), LineModel::Beam);
    CHECK(beam_ripple_bound(beam_sigma_line(4)) < 1e-10);
    CHECK(std::abs(wide.sum() - 160) < 1e-9 * 160);
}

TEST_CASE("beam: composited beams clamp at alpha 1 and follow the blend rules") {
    const Scene s = random_lines(30, 11);
    const CompositeOptions beam{.model = LineModel::Beam};
    CompositeOptions beam_rev = beam;
    beam_rev.reverse = true;
    CHECK(same_bytes(render_composited(s, Blend::Add, beam).image,
                     render_composited(s, Blend::Add, beam_rev).image));
    const Image im = render_composited(s, Blend::Over, beam).image;
    for (float v : im.rgba)
        REQUIRE((v >= 0 && v <= 1));
}

TEST_CASE("composite: a given base image is what the lines are blended onto") {
    // opaque_triangles with a base: the triangles are not rendered again; the base shows where
    // no line is, and a line blends onto it.
    Scene s = pixel_scene(16, 16);
    s.primitives.push_back(triangle({0, 0}, {16, 0}, {16, 16}, kGreen));
    s.primitives.push_back(line({2, 8.5}, {14, 8.5}, 1, kRed));
    const Image base(16, 16, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
    const Image im =
        render_composited(s, Blend::Over, {.opaque_triangles = true, .base = &base}).image;
    CHECK(im.at(3, 3) == base.at(3, 3));
    CHECK(im.at(5, 8) == glm::vec4(1, 0, 0, 1)); // inside the 1-px line: alpha 1
}

TEST_CASE("beam: opaque triangles in front hide the beam at the pixel centres they cover") {
    Scene s = pixel_scene(32, 32);
    s.depth_test = true;
    Primitive t1 = triangle({0, 0}, {16, 0}, {16, 32}, kGreen);
    Primitive t2 = triangle({0, 0}, {16, 32}, {0, 32}, kGreen);
    for (Primitive* t : {&t1, &t2})
        for (auto& v : t->vertices)
            v.z = 0.5; // nearer than the line at z = 0
    s.primitives = {t1, t2, line({2, 16}, {30, 16}, 1, kRed)};
    const auto prints =
        footprints(to_window(s), s, {.model = LineModel::Beam, .opaque_triangles = true});
    REQUIRE(prints.size() == 1);
    CHECK(prints[0].at(8, 15) == 0.0); // behind the left half
    // In the open: the beam's own value at the pixel centre (0.5 px off the line: 0.46).
    CHECK(prints[0].at(24, 15) == Approx(beam_line({24.5, 15.5}, {2, 16}, {30, 16}, 1)));
    CHECK(prints[0].at(24, 15) > 0.4);
}
