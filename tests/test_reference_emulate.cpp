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

constexpr FillRule kAllRules[] = {FillRule::TopLeft, FillRule::BottomLeft, FillRule::TopRight,
                                  FillRule::BottomRight};

bool left_owns(FillRule r) {
    return r == FillRule::TopLeft || r == FillRule::BottomLeft;
}
bool top_owns(FillRule r) {
    return r == FillRule::TopLeft || r == FillRule::TopRight;
}

// How many of `triangles` claim each pixel's sample (`position` in the pixel), each drawn
// alone: 0 or 1 per triangle, summed. Index y * width + x.
std::vector<int> claim_counts(int w, int h, const std::vector<Primitive>& triangles, FillRule rule,
                              glm::dvec2 position) {
    std::vector<int> count(std::size_t(w) * h, 0);
    const Sample sample[] = {{position, 1.0, 0.0}};
    for (const Primitive& t : triangles) {
        Scene one = pixel_scene(w, h);
        one.primitives = {t};
        const Image im = render_emulated(one, sample, fixed(rule));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                count[std::size_t(y) * w + x] += im.at(x, y).a > 0.5f;
    }
    return count;
}

// The scene mirrored left-right (x -> width - x) or top-bottom (y -> height - y).
Scene mirrored(Scene s, bool in_x, bool in_y) {
    for (Primitive& p : s.primitives)
        for (auto& v : p.vertices) {
            if (in_x) v.x = s.width - v.x;
            if (in_y) v.y = s.height - v.y;
        }
    return s;
}

Image mirrored(const Image& im, bool in_x, bool in_y) {
    Image out(im.width, im.height);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            out.set(in_x ? im.width - 1 - x : x, in_y ? im.height - 1 - y : y, im.at(x, y));
    return out;
}

} // namespace

TEST_CASE("emulate: each fill rule on a square's edges, worked by hand") {
    // The square [1, 3]^2 as two triangles (diagonal (1,1)-(3,3)), sampled at the integer
    // lattice (pixel (i, j) samples (i, j)): the 9 samples with x, y in {1, 2, 3} lie inside
    // or on an edge. A left-owning rule keeps x = 1 and drops x = 3, a right-owning one the
    // reverse; a top-owning rule keeps y = 3 and drops y = 1. So the claimed samples are
    //   top-left     x in {1, 2}, y in {2, 3}     top-right     x in {2, 3}, y in {2, 3}
    //   bottom-left  x in {1, 2}, y in {1, 2}     bottom-right  x in {2, 3}, y in {1, 2}
    // (the diagonal's (2, 2) by one of the two triangles, the corners by the rule on both axes).
    const std::vector<Primitive> square = {triangle({1, 1}, {3, 1}, {3, 3}),
                                           triangle({1, 1}, {3, 3}, {1, 3})};
    struct Case {
        FillRule rule;
        int x0, y0; // the claimed 2 x 2 block starts here
    };
    for (const Case c : {Case{FillRule::TopLeft, 1, 2}, Case{FillRule::TopRight, 2, 2},
                         Case{FillRule::BottomLeft, 1, 1}, Case{FillRule::BottomRight, 2, 1}}) {
        const std::vector<int> n = claim_counts(5, 5, square, c.rule, {0.0, 0.0});
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 5; ++x) {
                INFO("rule " << int(c.rule) << " sample (" << x << ", " << y << ")");
                const bool in_block = x >= c.x0 && x <= c.x0 + 1 && y >= c.y0 && y <= c.y0 + 1;
                CHECK(n[std::size_t(y) * 5 + x] == (in_block ? 1 : 0));
            }
    }
}

TEST_CASE("emulate: a fan sharing edges of every orientation claims each sample once") {
    // 24 triangles around the lattice point (8, 8), to the 24 lattice points of the square ring
    // |dx|, |dy| <= 3 around it: shared edges run through (8, 8) at every slope of p/q with
    // |p|, |q| <= 3 (horizontal, vertical, diagonals, steep and shallow), each traversed one way
    // by one triangle and the other way by its neighbour, and several pass through further
    // lattice samples ((9, 9), (10, 10), (8, 9), ...). Sampling the lattice: every sample
    // strictly inside the square [5, 11]^2, the shared vertex (8, 8) included, must be claimed
    // by exactly one triangle; one on the square's border is claimed once or not at all, as
    // moving it by (+e, -e^2) (top-left; the signs follow the rule's sides) into or out of
    // the square says: a tie rule is that infinitesimal nudge of the sample.
    std::vector<glm::dvec2> ring;
    for (int k = -3; k < 3; ++k)
        ring.push_back({8 + k, 5}); // bottom, going right
    for (int k = -3; k < 3; ++k)
        ring.push_back({11, 8 + k}); // right, going up
    for (int k = 3; k > -3; --k)
        ring.push_back({8 + k, 11}); // top, going left
    for (int k = 3; k > -3; --k)
        ring.push_back({5, 8 + k}); // left, going down
    REQUIRE(ring.size() == 24);
    std::vector<Primitive> fan;
    for (std::size_t k = 0; k < ring.size(); ++k)
        fan.push_back(triangle({8, 8}, ring[k], ring[(k + 1) % ring.size()]));
    for (FillRule rule : kAllRules) {
        const double ex = left_owns(rule) ? 1e-3 : -1e-3, ey = top_owns(rule) ? -1e-6 : 1e-6;
        const std::vector<int> n = claim_counts(16, 16, fan, rule, {0.0, 0.0});
        int claimed = 0;
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                const double px = x + ex, py = y + ey;
                const bool nudged_inside = px > 5 && px < 11 && py > 5 && py < 11;
                INFO("rule " << int(rule) << " sample (" << x << ", " << y << ")");
                CHECK(n[std::size_t(y) * 16 + x] == (nudged_inside ? 1 : 0));
                claimed += n[std::size_t(y) * 16 + x];
            }
        CHECK(claimed == 36); // 6 x 6: one border row and one column of the 7 x 7 lattice
    }
}

TEST_CASE("emulate: mirroring a scene swaps the sides of its fill rule") {
    // Triangles on the half-pixel lattice (exact at any snapping, and their edges run through
    // many pixel centres), overlapping in painter's order, sampled at the pixel centres. The
    // mirror image of a scene under a rule is the image of the mirrored scene under the rule
    // with that axis's side swapped: left-right swaps Left and Right, top-bottom Top and Bottom.
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> half(-4, 2 * 16 + 4);
    std::uniform_real_distribution<double> u(0, 1);
    Scene s = pixel_scene(16, 16);
    for (int k = 0; k < 40; ++k) {
        auto v = [&] { return glm::dvec2(half(rng) / 2.0, half(rng) / 2.0); };
        s.primitives.push_back(triangle(v(), v(), v(), {u(rng), u(rng), u(rng), 1}));
    }
    const Sample centre[] = {{{0.5, 0.5}, 1.0, 0.0}};
    auto swapped = [](FillRule r, bool in_x, bool in_y) {
        const bool left = left_owns(r) != in_x, top = top_owns(r) != in_y;
        return top ? (left ? FillRule::TopLeft : FillRule::TopRight)
                   : (left ? FillRule::BottomLeft : FillRule::BottomRight);
    };
    for (FillRule rule : kAllRules)
        for (const auto& [in_x, in_y] : {std::pair{true, false}, {false, true}, {true, true}}) {
            INFO("rule " << int(rule) << " mirrored in x " << in_x << ", in y " << in_y);
            const Image direct = render_emulated(s, centre, fixed(rule));
            const Image other =
                render_emulated(mirrored(s, in_x, in_y), centre, fixed(swapped(rule, in_x, in_y)));
            CHECK(mirrored(other, in_x, in_y).rgba == direct.rgba);
            // Not vacuous: the scene has samples on edges, so the swapped rule alone differs.
            CHECK(render_emulated(s, centre, fixed(swapped(rule, in_x, in_y))).rgba != direct.rgba);
        }
}

TEST_CASE("emulate: a sample on a shared vertical edge is hit exactly once") {
    // Shared edge x = 2 from (2,-1) to (2,2): the right triangle's left edge. The right one is
    // drawn first, so a double hit would show the left one's red, a miss the background.
    Scene s = pixel_scene(4, 1);
    s.primitives.push_back(triangle({2, -1}, {4, -1}, {2, 2}, kGreen)); // right of x = 2
    s.primitives.push_back(triangle({0, -1}, {2, -1}, {2, 2}, kRed));   // left of x = 2
    const Sample on_edge[] = {{{0.0, 0.5}, 1.0, 0.0}};                  // pixel 2 samples (2, 0.5)
    for (FillRule rule : kAllRules) {
        const Image im = render_emulated(s, on_edge, fixed(rule));
        // Left-owning rules: the right triangle's left edge owns (2, 0.5). Right-owning ones:
        // the left triangle's right edge (claim_counts' tests below show it is not a double
        // hit).
        CHECK(im.at(2, 0) == glm::vec4(left_owns(rule) ? kGreen : kRed));
        // (1, 0.5) lies ON the left triangle's slanted edge (0,-1)-(2,2), a left edge of it:
        // inside by the left-owning rules, outside (background) by the right-owning ones.
        CHECK(im.at(1, 0) == glm::vec4(left_owns(rule) ? kRed : kClear));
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
    // The right-owning rules decide horizontal edges as their left-owning twins.
    CHECK(render_emulated(top_left, on_edge, fixed(FillRule::TopRight)).at(0, 2) ==
          glm::vec4(kRed));
    CHECK(render_emulated(bottom_left, on_edge, fixed(FillRule::BottomRight)).at(0, 2) ==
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
    for (FillRule rule : kAllRules) {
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
