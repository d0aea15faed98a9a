// render_emulated: point sampling as a correct GL does it, checked on cases decided by hand
// (fill rule ties, subpixel snapping, motion, quantisation, depth) and against render_exact.
#include "reference/reference.h"
#include "reference_test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

using namespace aa;
using namespace aa::ref;
using namespace aa::ref::test;

namespace {

EmulateOptions fixed(FillRule rule = FillRule::TopLeft, int bits = 8) {
    EmulateOptions o;
    o.geometry = Geometry::Fixed;
    o.fill_rule = rule;
    o.subpixel_bits = bits;
    o.threads = 1;
    return o;
}

} // namespace

TEST_CASE("emulate: a sample on a shared vertical edge is hit exactly once") {
    // Shared edge x = 2 from (2,-1) to (2,2): the right triangle's left edge. The right one is
    // drawn first, so a double hit would show the left one's red, a miss the background.
    Scene s = pixel_scene(4, 1);
    s.primitives.push_back(triangle({2, -1}, {4, -1}, {2, 2}, kGreen)); // right of x = 2
    s.primitives.push_back(triangle({0, -1}, {2, -1}, {2, 2}, kRed));   // left of x = 2
    const Sample on_edge[] = {{{0.0, 0.5}, 1.0, 0.0}};                  // pixel 2 samples (2, 0.5)
    for (FillRule rule : {FillRule::TopLeft, FillRule::BottomLeft}) {
        const Image im = render_emulated(s, on_edge, fixed(rule));
        CHECK(im.at(2, 0) == glm::vec4(kGreen)); // left edges own their samples, both rules
        CHECK(im.at(1, 0) == glm::vec4(kRed));   // (1, 0.5) is inside the left one
    }
}

TEST_CASE("emulate: a sample on a shared horizontal edge follows the fill rule") {
    // Shared edge y = 2: the top edge of the lower triangle, the bottom edge of the upper one.
    const Primitive lower = triangle({0.5, -1}, {3, 2}, {-2, 2}, kRed);
    const Primitive upper = triangle({-2, 2}, {3, 2}, {0.5, 5}, kGreen);
    const Sample on_edge[] = {{{0.5, 0.0}, 1.0, 0.0}}; // pixel (0, 2) samples (0.5, 2)
    // Each rule's owner is drawn first, so a double hit would show the other colour.
    Scene top_left = pixel_scene(1, 4);
    top_left.primitives = {lower, upper};
    CHECK(render_emulated(top_left, on_edge, fixed(FillRule::TopLeft)).at(0, 2) == glm::vec4(kRed));
    Scene bottom_left = pixel_scene(1, 4);
    bottom_left.primitives = {upper, lower};
    CHECK(render_emulated(bottom_left, on_edge, fixed(FillRule::BottomLeft)).at(0, 2) ==
          glm::vec4(kGreen));
}

TEST_CASE("emulate: a tiling hits every sample on its vertices and edges exactly once") {
    // Unit squares split along alternating diagonals, samples at the integer lattice: every
    // sample lies on a vertex or an edge. No background may show (no miss), and drawing the
    // tiles in reverse order must change nothing (a sample claimed twice would change owner).
    Scene s = pixel_scene(8, 8);
    int k = 0;
    for (int y = -2; y < 10; ++y)
        for (int x = -2; x < 10; ++x) {
            const glm::dvec2 a(x, y), b(x + 1, y), c(x + 1, y + 1), d(x, y + 1);
            auto colour = [&] {
                ++k;
                return glm::dvec4(k % 256 / 255.0, k / 256 / 255.0, 0, 1);
            };
            if ((x + y) % 2) {
                s.primitives.push_back(triangle(a, b, c, colour()));
                s.primitives.push_back(triangle(a, c, d, colour()));
            } else {
                s.primitives.push_back(triangle(a, b, d, colour()));
                s.primitives.push_back(triangle(b, c, d, colour()));
            }
        }
    Scene reversed = s;
    std::reverse(reversed.primitives.begin(), reversed.primitives.end());
    const Sample lattice[] = {{{0.0, 0.0}, 1.0, 0.0}};
    for (FillRule rule : {FillRule::TopLeft, FillRule::BottomLeft}) {
        const Image a = render_emulated(s, lattice, fixed(rule));
        const Image b = render_emulated(reversed, lattice, fixed(rule));
        int misses = 0, doubles = 0;
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                misses += a.at(x, y).a == 0.0f;
                doubles += a.at(x, y) != b.at(x, y);
            }
        CHECK(misses == 0);
        CHECK(doubles == 0);
    }
}

TEST_CASE("emulate: vertex positions snap to 1/256 pixel") {
    // The triangle's left edge is at x = 1 + 0.45/256: snapped, it moves to x = 1, so the
    // sample at 1 + 0.2/256 falls inside; unsnapped it stays outside.
    Scene s = pixel_scene(3, 1);
    const double edge = 1 + 0.45 / 256;
    s.primitives.push_back(triangle({edge, -1}, {3, -1}, {edge, 3}, kRed));
    const Sample near_edge[] = {{{0.2 / 256, 0.5}, 1.0, 0.0}};
    CHECK(render_emulated(s, near_edge, fixed(FillRule::TopLeft, 8)).at(1, 0) == glm::vec4(kRed));
    CHECK(render_emulated(s, near_edge, fixed(FillRule::TopLeft, 0)).at(1, 0) == glm::vec4(kClear));
    // Rounding is to the nearest 1/256, not down: an edge at 1 + 0.6/256 snaps to 1 + 1/256,
    // right of a sample at 1 + 0.8/256.
    Scene t = pixel_scene(3, 1);
    const double edge2 = 1 + 0.6 / 256;
    t.primitives.push_back(triangle({edge2, -1}, {3, -1}, {edge2, 3}, kRed));
    const Sample right_of_edge[] = {{{0.8 / 256, 0.5}, 1.0, 0.0}};
    CHECK(render_emulated(t, right_of_edge, fixed(FillRule::TopLeft, 8)).at(1, 0) ==
          glm::vec4(kClear));
    CHECK(render_emulated(t, right_of_edge, fixed(FillRule::TopLeft, 0)).at(1, 0) ==
          glm::vec4(kRed));
    // Accumulation moves the geometry instead (by 0.5 - p) and samples the pixel centre: the
    // same point of the scene, the same decision once snapped.
    EmulateOptions jittered = fixed(FillRule::TopLeft, 8);
    jittered.geometry = Geometry::Jittered;
    // shifted edge 1 + 0.45/256 + 0.5 - 0.2/256 = 1.5 + 0.25/256 snaps to 1.5 = the centre:
    // exactly on the (left) edge, which owns it.
    CHECK(render_emulated(s, near_edge, jittered).at(1, 0) == glm::vec4(kRed));
}

TEST_CASE("emulate: time samples move the geometry (motion blur)") {
    Scene s = pixel_scene(4, 1);
    Primitive square = triangle({0, -1}, {1, -1}, {1, 2}, kRed);
    Primitive square2 = triangle({0, -1}, {1, 2}, {0, 2}, kRed);
    square.motion_translate = square2.motion_translate = {2, 0, 0};
    s.primitives = {square, square2}; // [0, 1] x [-1, 2] moving to [2, 3]
    const Sample shutter[] = {{{0.5, 0.5}, 0.5, 0.0}, {{0.5, 0.5}, 0.5, 1.0}};
    const Image im = render_emulated(s, shutter, fixed());
    CHECK(im.at(0, 0) == glm::vec4(0.5f, 0, 0, 0.5f));
    CHECK(im.at(1, 0) == glm::vec4(0.0f));
    CHECK(im.at(2, 0) == glm::vec4(0.5f, 0, 0, 0.5f));
    const Sample middle[] = {{{0.5, 0.5}, 1.0, 0.5}};
    CHECK(render_emulated(s, middle, fixed()).at(1, 0) == glm::vec4(kRed));
}

TEST_CASE("emulate: each pass quantised like an RGBA8 colour buffer") {
    Scene s = pixel_scene(2, 1);
    s.background = {0.1, 0.2, 0.7, 1.0};
    s.primitives.push_back(triangle({0, -1}, {1, -1}, {1, 2}, {0.3, 0.6, 0.1, 1}));
    s.primitives.push_back(triangle({0, -1}, {1, 2}, {0, 2}, {0.3, 0.6, 0.1, 1}));
    EmulateOptions o = fixed();
    o.pass_quantization_bits = 8;
    // Pixel 0: one pass inside (x = 0.25), one outside (x = 1.25 is pixel 1's); pixel 1 sees
    // the background twice.
    const Sample two[] = {{{0.25, 0.5}, 0.5, 0.0}, {{1.25, 0.5}, 0.5, 0.0}};
    const Image im = render_emulated(s, two, o);
    for (int c = 0; c < 3; ++c) {
        const double q_fg = quantize8(float(std::array{0.3, 0.6, 0.1}[c]));
        const double q_bg = quantize8(float(std::array{0.1, 0.2, 0.7}[c]));
        CHECK(im.at(0, 0)[c] == Approx(0.5 * q_fg + 0.5 * q_bg).margin(1e-7));
        CHECK(im.at(1, 0)[c] == Approx(q_bg).margin(1e-7));
    }
    CHECK(quantize8(0.3f) != 0.3f); // the check above can tell the difference
}

TEST_CASE("emulate: depth test at the sample, earlier wins ties") {
    Scene s = pixel_scene(4, 1);
    s.depth_test = true;
    Primitive a = triangle({-10, -10}, {20, -10}, {-10, 20}, kRed);
    Primitive b = triangle({-10, -10}, {20, -10}, {-10, 20}, kGreen);
    const Sample centre[] = {{{0.5, 0.5}, 1.0, 0.0}};
    s.primitives = {a, b}; // coplanar: GL_LESS keeps the first
    CHECK(render_emulated(s, centre, fixed()).at(1, 0) == glm::vec4(kRed));
    for (auto& v : b.vertices)
        v.z = 0.5 * (v.x - 2); // b nearer (larger z) right of x = 2
    s.primitives = {a, b};
    const Image im = render_emulated(s, centre, fixed());
    CHECK(im.at(1, 0) == glm::vec4(kRed));
    CHECK(im.at(2, 0) == glm::vec4(kGreen));
}

TEST_CASE("emulate: lines are their rectangles, points their discs") {
    Scene s = pixel_scene(5, 5);
    Primitive line;
    line.type = PrimitiveType::Line;
    line.vertices = {{0, 2, 0}, {4, 2, 0}};
    line.width = 2; // the rectangle [0, 4] x [1, 3]
    line.color = kRed;
    Primitive point;
    point.type = PrimitiveType::Point;
    point.vertices = {{2, 4, 0}};
    point.size = 1; // radius 0.5
    point.color = kGreen;
    s.primitives = {line, point};
    const Sample centre[] = {{{0.5, 0.5}, 1.0, 0.0}};
    const Image im = render_emulated(s, centre, fixed());
    for (int x = 0; x < 5; ++x)
        for (int y = 0; y < 4; ++y)
            CHECK(im.at(x, y) == glm::vec4(x < 4 && (y == 1 || y == 2) ? kRed : kClear));
    // The disc: (2.5, 4.5) is 0.707 from the centre: outside; (2, 4.5) at 0.5: on the circle,
    // inside (distance^2 <= r^2).
    CHECK(im.at(2, 4) == glm::vec4(kClear));
    const Sample on_circle[] = {{{0.0, 0.5}, 1.0, 0.0}};
    CHECK(render_emulated(s, on_circle, fixed()).at(2, 4) == glm::vec4(kGreen));
}

TEST_CASE("emulate: jittered geometry equals fixed geometry when nothing snaps") {
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0, 1), ux(-2, 18);
    Scene s = pixel_scene(16, 16);
    for (int k = 0; k < 20; ++k)
        s.primitives.push_back(triangle({ux(rng), ux(rng)}, {ux(rng), ux(rng)}, {ux(rng), ux(rng)},
                                        {u(rng), u(rng), u(rng), 1}));
    std::vector<Sample> samples;
    for (int k = 0; k < 5; ++k)
        samples.push_back({{u(rng), u(rng)}, 0.2, 0.0});
    EmulateOptions a = fixed(FillRule::TopLeft, 0), b = a;
    b.geometry = Geometry::Jittered;
    const Image ia = render_emulated(s, samples, a), ib = render_emulated(s, samples, b);
    double worst = 0;
    for (std::size_t k = 0; k < ia.rgba.size(); ++k)
        worst = std::max(worst, double(std::abs(ia.rgba[k] - ib.rgba[k])));
    // The same scene points are tested; only a sample within ~1e-13 px of an edge could flip.
    CHECK(worst < 1e-6);
}

TEST_CASE("emulate: an N x N grid converges to the exact image within 1/N") {
    // For a straight edge, each of the N sample columns of a pixel counts within one sample of
    // N times the covered fraction of that column: the pixel is off by at most N / N^2.
    constexpr int N = 16;
    std::vector<Sample> grid;
    for (int a = 0; a < N; ++a)
        for (int b = 0; b < N; ++b)
            grid.push_back({{(b + 0.5) / N, (a + 0.5) / N}, 1.0 / (N * N), 0});
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi);
    for (int trial = 0; trial < 6; ++trial) {
        const double t = angle(rng);
        const glm::dvec2 p(4.3, 3.7), d(std::cos(t), std::sin(t)), n(-d.y, d.x);
        Scene s = pixel_scene(8, 8);
        s.primitives.push_back(triangle(p - 100.0 * d, p + 100.0 * d, p + 100.0 * n, kRed));
        EmulateOptions o = fixed(FillRule::TopLeft, 0);
        o.geometry = Geometry::Jittered;
        const Image emu = render_emulated(s, grid, o);
        const Image exact = render_exact(s).image;
        double worst = 0;
        for (std::size_t k = 0; k < emu.rgba.size(); ++k)
            worst = std::max(worst, double(std::abs(emu.rgba[k] - exact.rgba[k])));
        INFO("angle " << t << " worst " << worst);
        CHECK(worst <= 1.0 / N + 1e-6);
        CHECK(worst > 0); // the two methods differ: the comparison is not vacuous
    }
}
