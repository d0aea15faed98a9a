// The exact reference against cases computed by hand: to_window's transforms and clipping,
// areas with closed forms, robustness cases (slivers, tiny/huge, far offsets), depth,
// determinism.
#include "reference/coverage.h"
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

// Area of {(x, y) in [0,1]^2 : a x + b y <= c}: the x-extent at height y is a clamped linear
// function of y; it is integrated piece by piece between its breakpoints (midpoint rule,
// exact for linear pieces and evaluated away from the breakpoints).
double half_plane_area(double a, double b, double c) {
    if (a == 0) { // a horizontal boundary: the measure of {y in [0, 1] : b y <= c}
        if (b == 0) return c >= 0 ? 1.0 : 0.0;
        const double y = std::clamp(c / b, 0.0, 1.0);
        return b > 0 ? y : 1.0 - y;
    }
    auto width = [&](double y) {
        const double x = std::clamp((c - b * y) / a, 0.0, 1.0);
        return a > 0 ? x : 1.0 - x;
    };
    std::vector<double> ys{0.0, 1.0};
    if (b != 0)
        for (double y : {c / b, (c - a) / b})
            if (y > 0 && y < 1) ys.push_back(y);
    std::sort(ys.begin(), ys.end());
    double area = 0;
    for (std::size_t k = 0; k + 1 < ys.size(); ++k)
        area += width(0.5 * (ys[k] + ys[k + 1])) * (ys[k + 1] - ys[k]);
    return area;
}

// Area of a disc of radius r centred in the unit square: the disc minus the four circular
// segments beyond the sides (they do not overlap while r < sqrt(2)/2).
double centred_disc_area(double r) {
    if (r <= 0.5) return std::numbers::pi * r * r;
    if (r >= std::sqrt(0.5)) return 1.0;
    const double segment = r * r * std::acos(0.5 / r) - 0.5 * std::sqrt(r * r - 0.25);
    return std::numbers::pi * r * r - 4 * segment;
}

double red_at(const Image& im, int x, int y) {
    return im.at(x, y).r;
}

Scene random_scene(int w, int h, int n, unsigned seed, bool with_round = true) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(-2, w + 2), uy(-2, h + 2), uc(0, 1), us(0.3, 6);
    Scene s = pixel_scene(w, h);
    s.background = {0.1, 0.2, 0.3, 1.0};
    for (int k = 0; k < n; ++k) {
        const glm::dvec4 col{uc(rng), uc(rng), uc(rng), 1.0};
        const int kind = with_round ? k % 5 : 0;
        const glm::dvec2 a{ux(rng), uy(rng)};
        if (kind == 3)
            s.primitives.push_back(line(a, {ux(rng), uy(rng)}, us(rng), col));
        else if (kind == 4)
            s.primitives.push_back(point(a, us(rng), col));
        else
            s.primitives.push_back(triangle(a, {ux(rng), uy(rng)}, {ux(rng), uy(rng)}, col));
    }
    return s;
}

} // namespace

TEST_CASE("to_window: ortho maps object pixels to window pixels, z to [0, 1]") {
    Scene s = pixel_scene(10, 10);
    s.primitives.push_back(triangle({1, 1}, {3, 1}, {1, 3}));
    const WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    const auto& poly = w.primitives[0].polygon;
    REQUIRE(poly.size() == 3);
    CHECK(poly[0] == glm::dvec2(1, 1));
    CHECK(poly[1] == glm::dvec2(3, 1));
    CHECK(poly[2] == glm::dvec2(1, 3));
    // glOrtho with near -1, far 1: z_ndc = -z_eye, window z = (z_ndc + 1) / 2 = 0.5 at z = 0.
    CHECK(w.primitives[0].depth.at(2, 2) == Approx(0.5).margin(1e-15));
}

TEST_CASE("to_window: a clockwise triangle becomes counter-clockwise") {
    Scene s = pixel_scene(10, 10);
    s.primitives.push_back(triangle({1, 1}, {1, 3}, {3, 1}));
    const WindowScene w = to_window(s);
    const auto& poly = w.primitives.at(0).polygon;
    const double twice = (poly[1].x - poly[0].x) * (poly[2].y - poly[0].y) -
                         (poly[1].y - poly[0].y) * (poly[2].x - poly[0].x);
    CHECK(twice == Approx(4.0));
}

TEST_CASE("to_window: glFrustum projection and depth by hand") {
    Scene s;
    s.width = s.height = 100;
    s.projection = {Projection::Kind::Frustum, -1, 1, -1, 1, 1, 10};
    s.primitives.push_back(point({0.5, 0.0}, 1.0));
    s.primitives[0].vertices[0].z = -2;
    const WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    // x_ndc = (2n/(r-l)) x / -z = 0.5 / 2 = 0.25 -> window (0.25 + 1) / 2 * 100 = 62.5.
    CHECK(w.primitives[0].center.x == Approx(62.5).epsilon(1e-14));
    CHECK(w.primitives[0].center.y == Approx(50.0).epsilon(1e-14));
    // z_ndc = ((f+n)/(f-n) * 2 - 2fn/(f-n)) / 2 = (22/9 - 20/9) / 2 = 1/9 -> window 5/9.
    CHECK(w.primitives[0].depth.c == Approx(5.0 / 9.0).epsilon(1e-14));
}

TEST_CASE("to_window: clipping at the near plane of a frustum") {
    // A vertex on the eye plane (z = 0) is behind the near plane (z = -1): both edges to it
    // are cut at z = -1, halfway, at (0.5, 0.5, -1) and (0, 0.5, -1). Projected, the polygon is
    // the square [50, 75]^2 of window pixels, its cut edge on the near plane (window z = 0).
    Scene s;
    s.width = s.height = 100;
    s.projection = {Projection::Kind::Frustum, -1, 1, -1, 1, 1, 10};
    Primitive t = triangle({0, 0}, {1, 0}, {0, 1});
    t.vertices[0].z = -2, t.vertices[1].z = -2, t.vertices[2].z = 0;
    s.primitives.push_back(t);
    const WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    const auto& poly = w.primitives[0].polygon;
    REQUIRE(poly.size() == 4);
    const glm::dvec2 expected[4] = {{50, 50}, {75, 50}, {75, 75}, {50, 75}};
    for (int k = 0; k < 4; ++k) {
        CHECK(poly[k].x == Approx(expected[k].x).epsilon(1e-13));
        CHECK(poly[k].y == Approx(expected[k].y).epsilon(1e-13));
    }
    CHECK(w.primitives[0].depth.at(60, 75) == Approx(0.0).margin(1e-13));
}

TEST_CASE("to_window: clipping at the far and near planes of an ortho volume") {
    // z = 3 - 0.6 y: |z| <= 1 keeps y in [10/3, 20/3]; the triangle x + y <= 10 there has
    // area integral of (10 - y) dy = 50/3.
    Scene s = pixel_scene(10, 10);
    Primitive t = triangle({0, 0}, {10, 0}, {0, 10});
    t.vertices[0].z = 3, t.vertices[1].z = 3, t.vertices[2].z = -3;
    s.primitives.push_back(t);
    const WindowScene ws = to_window(s);
    const WindowPrimitive& w = ws.primitives.at(0);
    double area = 0, ymin = 1e9, ymax = -1e9;
    for (std::size_t k = 0; k < w.polygon.size(); ++k) {
        const auto& a = w.polygon[k];
        const auto& b = w.polygon[(k + 1) % w.polygon.size()];
        area += 0.5 * (a.x * b.y - a.y * b.x);
        ymin = std::min(ymin, a.y), ymax = std::max(ymax, a.y);
    }
    CHECK(area == Approx(50.0 / 3.0).epsilon(1e-13));
    CHECK(ymin == Approx(10.0 / 3.0).epsilon(1e-13));
    CHECK(ymax == Approx(20.0 / 3.0).epsilon(1e-13));
}

TEST_CASE("to_window: the same primitives, in scene order, for any thread count") {
    // 1000 primitives (4 chunks of the parallel conversion) of every kind, some dropped (zero
    // length, clipped away): the kept ones must come out identical and in order.
    Scene s = pixel_scene(64, 64);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-10.0, 74.0);
    for (int k = 0; k < 1000; ++k) {
        const glm::dvec2 a(u(rng), u(rng)), b(u(rng), u(rng)), c(u(rng), u(rng));
        if (k % 3 == 0) s.primitives.push_back(triangle(a, b, c));
        if (k % 3 == 1) s.primitives.push_back(line(a, k % 7 == 1 ? a : b, 1.5));
        if (k % 3 == 2) {
            Primitive p = point(a, 2.0);
            if (k % 5 == 2) p.vertices[0].z = 2; // outside near..far: dropped
            s.primitives.push_back(p);
        }
    }
    const WindowScene one = to_window(s, {0.25, 0.5}, 0.0, 1);
    REQUIRE(one.primitives.size() < s.primitives.size()); // some were dropped
    for (int threads : {2, 3, 0}) {
        const WindowScene many = to_window(s, {0.25, 0.5}, 0.0, threads);
        REQUIRE(many.primitives.size() == one.primitives.size());
        for (std::size_t k = 0; k < one.primitives.size(); ++k) {
            const WindowPrimitive &a = one.primitives[k], &b = many.primitives[k];
            CHECK(a.source == b.source);
            CHECK(a.polygon == b.polygon);
            CHECK(a.center == b.center);
            CHECK(a.radius == b.radius);
            CHECK((a.depth.a == b.depth.a && a.depth.b == b.depth.b && a.depth.c == b.depth.c));
        }
    }
}

TEST_CASE("to_window: lines, points, zero length, motion") {
    Scene s = pixel_scene(10, 10);
    s.primitives.push_back(line({1, 1}, {5, 1}, 2.0));
    s.primitives.push_back(line({3, 3}, {3, 3}, 2.0)); // zero length: empty
    s.primitives.push_back(point({4, 4}, 3.0));
    Primitive far_point = point({4, 4}, 3.0);
    far_point.vertices[0].z = 2; // outside near..far: GL drops the point
    s.primitives.push_back(far_point);
    Primitive moving = triangle({0, 0}, {1, 0}, {0, 1});
    moving.motion_translate = {4, 2, 0};
    s.primitives.push_back(moving);

    const WindowScene w = to_window(s, {0, 0}, 0.5);
    REQUIRE(w.primitives.size() == 3);
    CHECK(w.primitives[0].source == 0);
    const auto& rect = w.primitives[0].polygon; // [1, 5] x [0, 2]
    REQUIRE(rect.size() == 4);
    CHECK(rect[0] == glm::dvec2(1, 0));
    CHECK(rect[2] == glm::dvec2(5, 2));
    CHECK(w.primitives[1].source == 2);
    CHECK(w.primitives[1].shape == WindowPrimitive::Shape::Disc);
    CHECK(w.primitives[1].radius == 1.5);
    CHECK(w.primitives[2].source == 4);
    CHECK(w.primitives[2].polygon[0] == glm::dvec2(2, 1)); // moved by 0.5 * (4, 2)
}

TEST_CASE("exact: a unit square covering a pixel exactly") {
    Scene s = pixel_scene(3, 3);
    s.primitives.push_back(triangle({1, 1}, {2, 1}, {2, 2}));
    s.primitives.push_back(triangle({1, 1}, {2, 2}, {1, 2}));
    const WindowScene w = to_window(s);
    const auto areas = pixel_areas(w, 1, 1);
    // Each half is 0.5 and the two halves share the diagonal: exact in binary.
    CHECK(areas[0] == 0.5);
    CHECK(areas[1] == 0.5);
    CHECK(areas[2] == 0.0);
    const ExactResult r = render_exact(s);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) {
            const glm::vec4 expected = (x == 1 && y == 1) ? glm::vec4(kRed) : glm::vec4(kClear);
            CHECK(r.image.at(x, y) == expected);
            CHECK(r.edge_mask[y * 3 + x] == 0); // one colour fills the pixel: no edge
        }
}

TEST_CASE("exact: half-plane through a pixel at many angles and offsets") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> angles;
    for (int k = 0; k < 8; ++k)
        angles.push_back(k * std::numbers::pi / 4); // axis, diagonal
    for (int k = 0; k < 120; ++k)
        angles.push_back(2 * std::numbers::pi * u(rng));
    double worst = 0;
    for (std::size_t k = 0; k < angles.size(); ++k) {
        const double theta = angles[k];
        // Half of the lines pass through the pixel centre (and, axis-aligned, along pixel
        // sides), the others through a random point of pixel (2, 2).
        const glm::dvec2 p = k % 2 ? glm::dvec2(2 + u(rng), 2 + u(rng)) : glm::dvec2(2.5, 2.5);
        const glm::dvec2 d(std::cos(theta), std::sin(theta)), n(-d.y, d.x);
        // A huge triangle: one edge on the line through p, the interior on the n side.
        Scene s = pixel_scene(5, 5);
        s.primitives.push_back(triangle(p - 1e4 * d, p + 1e4 * d, p + 1e4 * n));
        const WindowScene w = to_window(s);
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 5; ++i) {
                // n . (x + (i, j) - p) >= 0  <=>  -n . x <= n . ((i, j) - p)
                const double expected =
                    half_plane_area(-n.x, -n.y, glm::dot(n, glm::dvec2(i, j) - p));
                const double err = std::abs(pixel_areas(w, i, j)[0] - expected);
                if (err > 1e-10)
                    UNSCOPED_INFO("theta " << theta << " p " << p.x << "," << p.y << " pixel " << i
                                           << "," << j << " err " << err);
                worst = std::max(worst, err);
            }
    }
    INFO("worst half-plane error " << worst);
    // Vertices 1e4 px away: evaluating the edge at the pixel loses ~1e4 * 2^-52 ~ 2e-12 px.
    CHECK(worst < 1e-10);
}

TEST_CASE("exact: a disc centred in a pixel") {
    for (double r : {0.05, 0.3, 0.5, 0.52, 0.6, 0.68, 0.7, 0.75, 1.2}) {
        Scene s = pixel_scene(5, 5);
        s.primitives.push_back(point({2.5, 2.5}, 2 * r));
        const WindowScene w = to_window(s);
        double total = 0;
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 5; ++i)
                total += pixel_areas(w, i, j)[0];
        INFO("r = " << r);
        // Closed-form arcs: rounding only, ~1e-16 per slab.
        CHECK(pixel_areas(w, 2, 2)[0] == Approx(centred_disc_area(r)).margin(1e-13));
        CHECK(total == Approx(std::numbers::pi * r * r).margin(1e-12));
    }
}

TEST_CASE("exact: two triangles sharing an edge sum to exactly 1") {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int trial = 0; trial < 20; ++trial) {
        // A convex quad split along a diagonal that crosses many pixels.
        const glm::dvec2 a(1 + u(rng), 1 + u(rng)), b(14 + u(rng), 2 + u(rng)),
            c(13 + u(rng), 13 + u(rng)), d(2 + u(rng), 12 + u(rng));
        Scene s = pixel_scene(16, 16);
        s.primitives.push_back(triangle(a, b, c, kRed));
        s.primitives.push_back(triangle(a, c, d, kGreen));
        const WindowScene w = to_window(s);
        for (int j = 3; j < 11; ++j)
            for (int i = 3; i < 11; ++i) { // well inside the quad
                const auto areas = pixel_areas(w, i, j);
                CHECK(std::abs(areas[0] + areas[1] - 1.0) < 1e-12); // shared edge: no gap
                CHECK(areas[2] < 1e-12);
            }
    }
}

TEST_CASE("exact: tiny and huge triangles") {
    Scene s = pixel_scene(4, 4);
    // 1e-3 px legs: area 5e-7, inside pixel (1, 1), and one straddling the corner (2, 2).
    s.primitives.push_back(triangle({1.3, 1.4}, {1.301, 1.4}, {1.3, 1.401}));
    s.primitives.push_back(triangle({1.9995, 1.9995}, {2.0005, 1.9995}, {1.9995, 2.0005}));
    const WindowScene w = to_window(s);
    CHECK(pixel_areas(w, 1, 1)[0] == Approx(5e-7).epsilon(1e-9));
    double corner = 0;
    for (auto [i, j] : {std::pair{1, 1}, {2, 1}, {1, 2}, {2, 2}})
        corner += pixel_areas(w, i, j)[1];
    CHECK(corner == Approx(5e-7).epsilon(1e-9));
    // The one at the corner: a right triangle with legs 1e-3 and its right angle at
    // (2 - 5e-4, 2 - 5e-4); pixel (1, 1) holds the 5e-4 square, (2, 2) nothing.
    CHECK(pixel_areas(w, 1, 1)[1] == Approx(2.5e-7).epsilon(1e-9));
    CHECK(pixel_areas(w, 2, 2)[1] == Approx(0.0).margin(1e-18));

    // 1e6 px: covers the window, or cuts it along one edge.
    Scene h = pixel_scene(4, 4);
    h.primitives.push_back(triangle({-1e6, -1e6}, {1e6, -1e6}, {0, 1e6}));
    const ExactResult full = render_exact(h);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
            CHECK(full.image.at(x, y) == glm::vec4(kRed));
    Scene cut = pixel_scene(4, 4);
    const glm::dvec2 p(2.2, 1.7), d = glm::normalize(glm::dvec2(1, 0.3)), n(-d.y, d.x);
    cut.primitives.push_back(triangle(p - 1e6 * d, p + 1e6 * d, p + 1e6 * n));
    const WindowScene wc = to_window(cut);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            // Coordinates of 1e6 carry 1e6 * 2^-52 ~ 2e-10 px rounding.
            CHECK(pixel_areas(wc, i, j)[0] ==
                  Approx(half_plane_area(-n.x, -n.y, glm::dot(n, glm::dvec2(i, j) - p)))
                      .margin(1e-8));
}

TEST_CASE("exact: slivers") {
    // Thickness t(x) = 1e-6 (x - 0.5) / 10 over x in [0.5, 10.5], all inside row 0.
    Scene s = pixel_scene(12, 2);
    s.primitives.push_back(triangle({0.5, 0.3}, {10.5, 0.3}, {10.5, 0.3 + 1e-6}));
    const WindowScene w = to_window(s);
    for (int i = 0; i < 12; ++i) {
        const double x0 = std::clamp(double(i), 0.5, 10.5), x1 = std::clamp(i + 1.0, 0.5, 10.5);
        const double expected = 1e-7 * 0.5 * ((x1 - 0.5) * (x1 - 0.5) - (x0 - 0.5) * (x0 - 0.5));
        // The edges have slopes up to 1e7 in x(y): x is known to ~1e7 * 2^-52 px over slabs
        // ~1e-6 high, an area error ~1e-15.
        CHECK(pixel_areas(w, i, 0)[0] == Approx(expected).margin(1e-14));
    }
    // A slanted sliver: the pixel areas add up to its area.
    Scene t = pixel_scene(10, 8);
    const glm::dvec2 a(0.2, 0.1), b(9.7, 7.3), c(9.7 + 3e-7, 7.3 - 1e-7);
    t.primitives.push_back(triangle(a, b, c));
    const WindowScene wt = to_window(t);
    double total = 0;
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 10; ++i)
            total += pixel_areas(wt, i, j)[0];
    const double area = 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    CHECK(total == Approx(area).epsilon(1e-6)); // area ~1.4e-6: 1e-12 absolute
}

TEST_CASE("exact: vertices on pixel corners") {
    Scene s = pixel_scene(4, 4);
    s.primitives.push_back(triangle({1, 1}, {3, 1}, {1, 3}));
    const WindowScene w = to_window(s);
    // The hypotenuse x + y = 4 runs through the corners (3,1), (2,2), (1,3).
    CHECK(pixel_areas(w, 1, 1)[0] == 1.0);
    CHECK(pixel_areas(w, 2, 1)[0] == 0.5);
    CHECK(pixel_areas(w, 1, 2)[0] == 0.5);
    CHECK(pixel_areas(w, 2, 2)[0] == 0.0);
    CHECK(pixel_areas(w, 0, 0)[0] == 0.0);
    const ExactResult r = render_exact(s);
    CHECK(r.edge_mask[1 * 4 + 1] == 0);
    CHECK(r.edge_mask[1 * 4 + 2] == 1);
    CHECK(r.edge_mask[2 * 4 + 1] == 1);
    CHECK(r.edge_mask[2 * 4 + 2] == 0);
}

TEST_CASE("exact: the same scene offset by 1e5 and 1e7 gives the same image") {
    const Scene base = random_scene(16, 16, 30, 11);
    const Image expected = render_exact(base).image;
    for (double offset : {1e5, 1e7}) {
        Scene s = base;
        s.projection.left += offset, s.projection.right += offset;
        s.projection.bottom += offset, s.projection.top += offset;
        for (auto& p : s.primitives)
            for (auto& v : p.vertices)
                v.x += offset, v.y += offset;
        const Image im = render_exact(s).image;
        double worst = 0;
        for (std::size_t k = 0; k < im.rgba.size(); ++k)
            worst = std::max(worst, double(std::abs(im.rgba[k] - expected.rgba[k])));
        INFO("offset " << offset << ": worst " << worst);
        // At 1e7 the vertices themselves round to 2^-29 ~ 2e-9 px: areas move ~1e-8.
        CHECK(worst <= 1e-6);
    }
}

TEST_CASE("exact: painter's order, later on top") {
    Scene s = pixel_scene(3, 3);
    s.primitives.push_back(triangle({0, 0}, {3, 0}, {0, 3}, kRed)); // covers pixel (0,0)
    s.primitives.push_back(triangle({-1, -1}, {0.5, -1}, {0.5, 1.5}, kGreen));
    const WindowScene w = to_window(s);
    // Green in pixel (0, 0): x <= 0.5 and right of its long edge x = -0.4 + 0.6 y (from
    // (-1,-1) to (0.5,1.5)), which enters the pixel at y = 2/3.
    const double green = half_plane_area(1, 0, 0.5) - half_plane_area(1, -0.6, -0.4);
    CHECK(green == Approx(0.5 - 1.0 / 30.0));
    const auto areas = pixel_areas(w, 0, 0);
    CHECK(areas[1] == Approx(green).margin(1e-15));
    CHECK(areas[0] == Approx(1 - green).margin(1e-15));
    std::swap(s.primitives[0], s.primitives[1]); // red on top now covers all of it
    const auto swapped = pixel_areas(to_window(s), 0, 0);
    CHECK(swapped[1] == 1.0);
    CHECK(swapped[0] == 0.0);
}

TEST_CASE("exact: depth-tested interpenetrating triangles split along a line") {
    // A is tilted: z_obj = 0.1 (x - 0.5 y - 2); B is flat at z_obj = 0. Window z = 0.5 -
    // 0.5 z_obj, so A is nearer where x - 0.5 y - 2 > 0. Both are big and get clipped by the
    // near/far planes (|z_obj| <= 1), which still leaves the whole window covered.
    auto make = [](bool a_first) {
        Scene s = pixel_scene(8, 8);
        s.depth_test = true;
        Primitive a = triangle({-100, -100}, {100, -100}, {0, 100}, kRed);
        Primitive b = triangle({-100, -100}, {100, -100}, {0, 100}, kGreen);
        for (auto& v : a.vertices)
            v.z = 0.1 * (v.x - 0.5 * v.y - 2);
        if (a_first)
            s.primitives = {a, b};
        else
            s.primitives = {b, a};
        return s;
    };
    for (bool a_first : {true, false}) {
        const WindowScene w = to_window(make(a_first));
        const int ia = a_first ? 0 : 1;
        double worst = 0;
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) {
                // A shows where x - 0.5 y > 2, i.e. -(x + i) + 0.5 (y + j) < -2 locally.
                const double expected = 1 - half_plane_area(1, -0.5, 2 - i + 0.5 * j);
                worst = std::max(worst, std::abs(pixel_areas(w, i, j)[ia] - expected));
            }
        INFO("a first: " << a_first << " worst " << worst);
        // Exact but for the depth tie tolerance (1e-12 in window z), which moves the split by
        // 1e-12 / |grad(z_a - z_b)| = 1e-12 / 0.05 = 2e-11 px (measured 2.0e-11).
        CHECK(worst < 1e-10);
    }
}

TEST_CASE("exact: bit-identical images for 1, 2 and 3 threads") {
    Scene s = random_scene(64, 48, 200, 5);
    const ExactResult one = render_exact(s, {1, 0, {0, 0}});
    for (int threads : {2, 3}) {
        const ExactResult many = render_exact(s, {threads, 0, {0, 0}});
        CHECK(std::memcmp(one.image.rgba.data(), many.image.rgba.data(),
                          one.image.rgba.size() * sizeof(float)) == 0);
        CHECK(one.edge_mask == many.edge_mask);
    }
    s.depth_test = true;
    for (auto& p : s.primitives)
        for (auto& v : p.vertices)
            v.z = 0.01 * (v.x - v.y) * ((p.color.r > 0.5) ? 1 : -1);
    const ExactResult d1 = render_exact(s, {1, 0, {0, 0}});
    const ExactResult d2 = render_exact(s, {2, 0, {0, 0}});
    CHECK(std::memcmp(d1.image.rgba.data(), d2.image.rgba.data(),
                      d1.image.rgba.size() * sizeof(float)) == 0);
}

TEST_CASE("exact: bit-identical for 1, 2 and 3 threads with thousands of primitives") {
    // From kOneChunkBelow primitives the row lists are built in chunks, 1 on one thread and 8 a
    // thread on more, each with its own row counts and list of tall primitives; every row's list
    // must come out ascending whatever the count. Mostly small triangles (one entry per row they
    // touch) among large ones (the 8-row bands), some points and lines, painter's and depth.
    constexpr int kPrimitives = 6000;
    static_assert(kPrimitives >= aa::ref::detail::Coverage::kOneChunkBelow, "one chunk only");
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    Scene s = pixel_scene(64, 64);
    for (int k = 0; k < kPrimitives; ++k) {
        const double r = k % 40 == 0 ? 20 * u(rng) : 0.2 + 2.5 * u(rng);
        const glm::dvec2 c(70 * u(rng) - 3, 70 * u(rng) - 3);
        auto at = [&] { return c + r * glm::dvec2(2 * u(rng) - 1, 2 * u(rng) - 1); };
        const glm::dvec4 col{u(rng), u(rng), u(rng), 1.0};
        if (k % 97 == 0)
            s.primitives.push_back(point(c, 1 + 4 * u(rng), col));
        else if (k % 89 == 0)
            s.primitives.push_back(line(c, at(), 1 + 2 * u(rng), col));
        else
            s.primitives.push_back(triangle(at(), at(), at(), col));
    }
    for (bool depth : {false, true}) {
        s.depth_test = depth;
        for (auto& p : s.primitives)
            for (auto& v : p.vertices)
                v.z = depth ? 0.4 * (u(rng) - 0.5) : 0.0;
        const ExactResult one = render_exact(s, {1, 0, {0, 0}});
        for (int threads : {2, 3}) {
            INFO("depth " << depth << ", threads " << threads);
            const ExactResult many = render_exact(s, {threads, 0, {0, 0}});
            CHECK(std::memcmp(one.image.rgba.data(), many.image.rgba.data(),
                              one.image.rgba.size() * sizeof(float)) == 0);
            CHECK(one.edge_mask == many.edge_mask);
        }
    }
}

TEST_CASE("exact: edge mask marks partly covered pixels only") {
    Scene s = pixel_scene(6, 6);
    s.primitives.push_back(triangle({0, 0}, {6, 0}, {0, 6}));
    const ExactResult r = render_exact(s);
    for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 6; ++x) {
            // The hypotenuse x + y = 6 passes only through pixel corners: pixels on it are
            // half covered, the others full or empty.
            const bool on_edge = x + y == 5;
            CHECK(r.edge_mask[y * 6 + x] == on_edge);
            CHECK(red_at(r.image, x, y) == (x + y < 5 ? 1.0f : on_edge ? 0.5f : 0.0f));
        }
}

TEST_CASE("exact: offset_px shifts the geometry in window space") {
    Scene s = pixel_scene(4, 4);
    s.primitives.push_back(triangle({1, 1}, {2, 1}, {1, 2}));
    const WindowScene a = to_window(s, {0.25, -0.5});
    CHECK(a.primitives[0].polygon[0] == glm::dvec2(1.25, 0.5));
}

TEST_CASE("exact: depth ties go to the earlier primitive (GL_LESS)") {
    // The same triangle twice, then a different one in the same plane (z = 0.1 x): where they
    // overlap, the first drawn keeps the pixel, partly covered pixels included.
    Scene s = pixel_scene(6, 6);
    s.depth_test = true;
    Primitive a = triangle({0.3, 0.2}, {5.6, 0.9}, {2.2, 5.7}, kRed);
    Primitive b = a;
    b.color = kGreen;
    Primitive c = triangle({0.1, 0.1}, {5.9, 0.1}, {5.9, 5.9}, {0, 0, 1, 1});
    for (Primitive* p : {&a, &b, &c})
        for (auto& v : p->vertices)
            v.z = 0.1 * v.x;
    s.primitives = {a, b, c};
    const WindowScene w = to_window(s);
    Scene alone = s;
    alone.primitives = {a};
    const WindowScene wa = to_window(alone);
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 6; ++i) {
            const auto areas = pixel_areas(w, i, j);
            CHECK(areas[0] == Approx(pixel_areas(wa, i, j)[0]).margin(1e-12));
            CHECK(areas[1] == 0.0);
        }
}
