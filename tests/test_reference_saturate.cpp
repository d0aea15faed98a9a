// The saturate model (reference/saturate.h): identities that follow from the blend equations,
// checked on scenes where the answer is known independently.
#include <catch2/catch.hpp>

#include "reference/depth_order.h"
#include "reference/reference.h"
#include "reference/saturate.h"
#include "reference/window_geometry.h"

#include <algorithm>
#include <cmath>
#include <random>

using namespace aa;
using namespace aa::ref;

namespace {

WindowPrimitive polygon(std::vector<glm::dvec2> v, glm::dvec4 colour) {
    WindowPrimitive p;
    p.polygon = WindowPolygon(v);
    if (signed_area(p.polygon) < 0) std::reverse(p.polygon.begin(), p.polygon.end());
    p.color = colour;
    return p;
}

WindowPrimitive disc(glm::dvec2 c, double r, glm::dvec4 colour) {
    WindowPrimitive p;
    p.shape = WindowPrimitive::Shape::Disc;
    p.center = c;
    p.radius = r;
    p.color = colour;
    return p;
}

WindowScene window(int w, int h, glm::dvec4 background) {
    WindowScene s;
    s.width = w, s.height = h;
    s.background = background;
    return s;
}

double max_rgb_difference(const Image& a, const Image& b) {
    double m = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c)
                m = std::max(m, double(std::abs(a.at(x, y)[c] - b.at(x, y)[c])));
    return m;
}

// Colours on the 8-bit grid, so that quantising them changes nothing.
glm::dvec4 grid_colour(int r, int g, int b) {
    return {r / 255.0, g / 255.0, b / 255.0, 1.0};
}

// A one-colour mesh: a grid of cells over [lo, hi]^2 with jittered interior vertices, each cell
// split into two triangles. Shared edges cross pixels at all angles and offsets.
WindowPrimitives mesh(double lo, double hi, int cells, glm::dvec4 colour, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<> jitter(-0.3, 0.3);
    const double step = (hi - lo) / cells;
    std::vector<glm::dvec2> v((cells + 1) * (cells + 1));
    for (int j = 0; j <= cells; ++j)
        for (int i = 0; i <= cells; ++i) {
            glm::dvec2 p(lo + i * step, lo + j * step);
            if (i > 0 && i < cells) p.x += jitter(rng) * step;
            if (j > 0 && j < cells) p.y += jitter(rng) * step;
            v[j * (cells + 1) + i] = p;
        }
    WindowPrimitives out;
    for (int j = 0; j < cells; ++j)
        for (int i = 0; i < cells; ++i) {
            const auto& a = v[j * (cells + 1) + i];
            const auto& b = v[j * (cells + 1) + i + 1];
            const auto& c = v[(j + 1) * (cells + 1) + i + 1];
            const auto& d = v[(j + 1) * (cells + 1) + i];
            out.push_back(polygon({a, b, c}, colour));
            out.push_back(polygon({a, c, d}, colour));
        }
    return out;
}

} // namespace

TEST_CASE("saturate: primitives that share no pixel give the exact image", "[saturate]") {
    // Each shape alone in its 12-pixel tile on a grey background.
    WindowScene s = window(96, 96, grid_colour(100, 110, 120));
    std::mt19937 rng(7);
    std::uniform_real_distribution<> u(0, 1);
    for (int ty = 0; ty < 8; ++ty)
        for (int tx = 0; tx < 8; ++tx) {
            const glm::dvec2 o(tx * 12 + 2, ty * 12 + 2);
            const glm::dvec4 colour = grid_colour(int(255 * u(rng)), int(255 * u(rng)), 200);
            auto at = [&] { return o + 8.0 * glm::dvec2(u(rng), u(rng)); };
            if ((tx + ty) % 3 == 0)
                s.primitives.push_back(disc(o + glm::dvec2(4), 0.2 + 3.7 * u(rng), colour));
            else
                s.primitives.push_back(polygon({at(), at(), at()}, colour));
        }
    const Image exact = render_exact(s, 1).image;
    // Exact arithmetic: a C + (1 - a) background, as render_exact; double rounding only.
    CHECK(max_rgb_difference(render_saturate(s, {.quantize_bits = 0}), exact) <= 1e-6);
    // RGBA8: the source alpha rounds (half a step, times |C - background| <= 1), and so do the
    // two blends (half a step each): 1.5 steps at most.
    const double q8 = max_rgb_difference(render_saturate(s), exact);
    CHECK(q8 <= 1.5 / 255 + 1e-7);
    CHECK(q8 > 0); // the rounding is modelled
}

TEST_CASE("saturate: RGBA8 values stay on the 8-bit grid", "[saturate]") {
    WindowScene s = window(32, 32, grid_colour(0, 0, 0));
    s.primitives = mesh(1.3, 30.6, 5, glm::dvec4(0.3, 0.55, 0.91, 0.8), 3);
    const Image img = render_saturate(s);
    for (float v : img.rgba)
        REQUIRE(std::abs(v * 255 - std::round(v * 255)) < 1e-4);
}

TEST_CASE("seams: one-colour mesh on black, saturate against over", "[saturate]") {
    const glm::dvec4 colour = grid_colour(204, 153, 102);
    const int cells = GENERATE(4, 9);
    WindowScene s = window(64, 64, grid_colour(0, 0, 0));
    s.primitives = mesh(3.3, 60.7, cells, colour, unsigned(cells));
    const Image sat = render_saturate(s);
    const Image over = render_saturate(s, {.blend = CoverageBlend::Over});
    const Image over_exact = render_saturate(s, {.blend = CoverageBlend::Over, .quantize_bits = 0});
    double sat_worst = 0, sat_worst_vertex = 0, max_leak = 0, formula_worst = 0;
    int edge_pixels = 0;
    // Pixels wholly inside the mesh's outline [3.3, 60.7]^2: every one is covered in full by the
    // union of the triangles, so the exact image is the colour there.
    for (int y = 4; y < 60; ++y)
        for (int x = 4; x < 60; ++x) {
            // Over from black: C (1 - prod(1 - a_k)), the book's a1 C + (1 - a1) a2 C + ...
            double uncovered = 1;
            int touching = 0;
            for (std::size_t p = 0; p < s.primitives.size(); ++p) {
                const double a = primitive_area(s, p, x, y);
                uncovered *= 1 - a;
                touching += a > 0;
            }
            formula_worst = std::max(formula_worst,
                                     std::abs(over_exact.at(x, y).r - colour.r * (1 - uncovered)));
            const double sat_error = std::abs(sat.at(x, y).r - colour.r);
            (touching <= 2 ? sat_worst : sat_worst_vertex) =
                std::max(touching <= 2 ? sat_worst : sat_worst_vertex, sat_error);
            if (touching < 2) continue;
            ++edge_pixels;
            max_leak = std::max(max_leak, 1 - over.at(x, y).r / colour.r);
        }
    INFO(cells << " cells: " << edge_pixels << " pixels on shared edges");
    // Saturate closes every seam. On a shared edge (two triangles in the pixel) the two
    // quantised alphas add up to 1 within a step (half a step each) and the two blends round by
    // half a step each: 2/255 (measured 1/255). Where n triangles meet at a vertex, n/255
    // at most (measured 2/255 where up to six meet; bound 4/255).
    CHECK(sat_worst <= 2.0 / 255 + 1e-7);
    CHECK(sat_worst_vertex <= 4.0 / 255 + 1e-7);
    // Over leaks the background: the blend equation's prediction holds to double rounding...
    CHECK(formula_worst <= 1e-6);
    // ... and the leak is large: an edge through a pixel's middle leaks (1 - 0.5)^2 = 1/4 of
    // the colour, where three triangles meet more. Measured 0.33 of C at most here (a vertex).
    CHECK(edge_pixels > 50);
    CHECK(max_leak >= 0.2);
    CHECK(max_leak <= 0.5);
}

TEST_CASE("saturate: the first primitive to cover a pixel owns it", "[saturate]") {
    const glm::dvec4 red = grid_colour(255, 0, 0), blue = grid_colour(0, 0, 255);
    WindowScene s = window(32, 32, grid_colour(0, 255, 0));
    const WindowPrimitive front =
        polygon({{4.5, 4.5}, {20.5, 4.5}, {20.5, 20.5}, {4.5, 20.5}}, red);
    const WindowPrimitive back =
        polygon({{10.25, 10.25}, {28, 10.25}, {28, 28}, {10.25, 28}}, blue);
    s.primitives = {front, back};
    const Image sorted = render_saturate(s),
                exact = render_exact([&] {
                            WindowScene painter = s;
                            painter.primitives = {back, front}; // render_exact: later on top
                            return painter;
                        }())
                            .image;
    CHECK(sorted.at(15, 15) == glm::vec4(1, 0, 0, 1)); // inside both: the front's colour
    CHECK(sorted.at(25, 25).b == 1.0f);
    // Away from the two pixels where the squares' edges cross, front to back saturate is exact
    // within the rounding. In pixel (20, 10) the front covers the left half and the back the
    // top 3/4: exact blue 3/8 and background 1/8; saturate hands the back the whole free half.
    Image masked = sorted;
    for (glm::ivec2 p : {glm::ivec2(20, 10), glm::ivec2(10, 20)})
        masked.set(p.x, p.y, exact.at(p.x, p.y));
    CHECK(max_rgb_difference(masked, exact) <= 1.5 / 255 + 1e-7);
    CHECK(exact.at(20, 10).g == Approx(0.125).margin(1e-6));
    CHECK(sorted.at(20, 10).g == 0.0f);
    CHECK(sorted.at(20, 10).b == Approx(0.5).margin(0.5 / 255));
    // Unsorted, the back one wins the overlap: what --unsorted shows.
    s.primitives = {back, front};
    const Image unsorted = render_saturate(s);
    CHECK(unsorted.at(15, 15) == glm::vec4(0, 0, 1, 1));
}

TEST_CASE("saturate: correlated coverage is the algorithm's own error", "[saturate]") {
    // A and B both cover the left half of pixel (1, 1), A in front. Exact: A/2 + background/2.
    // Saturate assumes the two coverages independent-ish and hands B the free half: A/2 + B/2.
    const glm::dvec4 a = grid_colour(255, 0, 0), b = grid_colour(0, 0, 255);
    WindowScene s = window(3, 3, grid_colour(0, 255, 0));
    s.primitives = {polygon({{0, 0}, {1.5, 0}, {1.5, 3}, {0, 3}}, a),
                    polygon({{0, 0}, {1.5, 0}, {1.5, 3}, {0, 3}}, b)};
    const glm::vec4 got = render_saturate(s, {.quantize_bits = 0}).at(1, 1);
    CHECK(got.r == Approx(0.5).margin(1e-12));
    CHECK(got.b == Approx(0.5).margin(1e-12));
    CHECK(got.g == Approx(0.0).margin(1e-12));
    const glm::vec4 exact = render_exact(s, 1).image.at(1, 1);
    CHECK(exact.b == Approx(0.5).margin(1e-6)); // painter: B (later) on top in render_exact
    CHECK(exact.g == Approx(0.5).margin(1e-6));
}

// ---- The front-to-back order (reference/depth_order.h) --------------------------------------

namespace {
WindowPrimitive at_depth(std::vector<glm::dvec2> v, double a, double b, double c) {
    WindowPrimitive p = polygon(std::move(v), glm::dvec4(1));
    p.depth = {a, b, c};
    return p;
}
} // namespace

TEST_CASE("depth order: painter's scenes reverse, depth scenes sort by overlap", "[order]") {
    WindowScene s = window(64, 64, glm::dvec4(0, 0, 0, 1));
    s.primitives = {at_depth({{1, 1}, {30, 1}, {15, 30}}, 0, 0, 0.9),    // far
                    at_depth({{40, 40}, {60, 40}, {50, 60}}, 0, 0, 0.1), // apart from all
                    at_depth({{10, 5}, {40, 5}, {20, 35}}, 0, 0, 0.2)};  // over the first
    CHECK(front_to_back_order(s).front_to_back == std::vector<std::size_t>{2, 1, 0});
    s.depth_test = true;
    const DepthOrder d = front_to_back_order(s);
    // 2 is in front of 0 where they overlap; 1 overlaps nothing and keeps its file place among
    // the ready ones (smallest index first).
    CHECK(d.front_to_back == std::vector<std::size_t>{1, 2, 0});
    CHECK(d.overlapping_pairs == 1);
    CHECK(d.interpenetrating_pairs == 0);
    // Equal depths: the earlier primitive is in front (GL_LESS keeps it).
    s.primitives[2].depth = s.primitives[0].depth;
    CHECK(front_to_back_order(s).front_to_back == std::vector<std::size_t>{0, 1, 2});
    // Touching along an edge is no overlap: a mesh's neighbours do not constrain each other.
    s.primitives = {at_depth({{0, 0}, {10, 0}, {0, 10}}, 0, 0, 0.9),
                    at_depth({{10, 0}, {10, 10}, {0, 10}}, 0, 0, 0.1)};
    CHECK(front_to_back_order(s).overlapping_pairs == 0);
}

TEST_CASE("depth order: interpenetration is counted, a cycle refused", "[order]") {
    WindowScene s = window(64, 64, glm::dvec4(0, 0, 0, 1));
    s.depth_test = true;
    // Depth planes crossing at x = 30 inside the overlap.
    s.primitives = {at_depth({{0, 0}, {60, 0}, {30, 60}}, 0.01, 0, 0.2),
                    at_depth({{0, 10}, {60, 10}, {30, 50}}, -0.01, 0, 0.8)};
    CHECK(front_to_back_order(s).interpenetrating_pairs == 1);
    // Three bars, each over the next: 0 over 1 at the left, 1 over 2 at the top, 2 over 0.
    s.primitives = {at_depth({{0, 0}, {40, 0}, {40, 8}, {0, 8}}, 0.02, 0, 0.1),      // z 0.1..0.9
                    at_depth({{32, 0}, {40, 0}, {40, 40}, {32, 40}}, 0, 0.02, 0.05), // low=near
                    at_depth({{0, 32}, {40, 32}, {40, 40}, {0, 40}}, -0.02, 0, 0.95)};
    // Pairs: 0/1 overlap at x 32..40, y 0..8: 0 is at 0.74..0.9, 1 at 0.05..0.21: 1 in front.
    // 1/2 at y 32..40: 1 at 0.69..0.85, 2 at 0.15..0.31: 2 in front. 0/2 do not overlap: no
    // cycle yet.
    CHECK_NOTHROW(front_to_back_order(s));
    // A fourth bar closing the ring: over 2's left end and under 0's left end.
    s.primitives.push_back(at_depth({{0, 0}, {8, 0}, {8, 40}, {0, 40}}, 0, -0.02, 0.9));
    // 3/0 at y 0..8: 3 at 0.74..0.9 vs 0 at 0.1..0.26: 0 in front; 3/2 at y 32..40: 3 at
    // 0.1..0.26 vs 2 at 0.79..0.95: 3 in front. 1 > ... : 0 > 3 > 2 > 1 > 0, a cycle.
    CHECK_THROWS_WITH(front_to_back_order(s), Catch::Contains("cyclic overlap"));
}
