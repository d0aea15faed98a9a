// The geometry module (geometry/window.h, geometry/depth_order.h) by itself: the window
// transform, near/far clipping, depth planes and the front-to-back order, against values worked
// out by hand in the comments. Both the GL side and the reference use this module, so a bug in
// it would show the same on both sides of every comparison: only these tests can catch it.
#include <catch2/catch.hpp>

#include "core/errors.h"
#include "geometry/depth_order.h"
#include "geometry/window.h"
#include "scene/build.h"

#include <algorithm>
#include <cmath>
#include <vector>

using namespace aa;
using namespace aa::geom;

namespace {

// Several double operations on values up to ~100 round to ~1e-14; 1e-12 leaves room and is
// still far below anything a pixel or a depth buffer resolves (2^-24 ~ 6e-8).
constexpr double kEps = 1e-12;

// glOrtho(0, 100, 0, 100, 1, 3) on a 100 x 100 window: eye x, y are window pixels, eye z from
// -1 (near, window z 0) to -3 (far, window z 1), z_w = (-z_e - 1) / 2. Every value in the
// cases below is exact in binary, so most comparisons are exact.
Scene pixel_scene() {
    Scene s;
    s.width = s.height = 100;
    s.projection = {Projection::Kind::Ortho, 0.0, 100.0, 0.0, 100.0, 1.0, 3.0};
    return s;
}

// scene/build.h's builders in the primitives' default colour (white): geometry ignores it.
Primitive triangle(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    return build::triangle(a, b, c, glm::dvec4(1.0));
}
Primitive line(glm::dvec3 a, glm::dvec3 b, double width, LineCap caps = LineCap::Butt) {
    return build::line(a, b, width, glm::dvec4(1.0), caps);
}
Primitive point(glm::dvec3 c, double size) { return build::point(c, size, glm::dvec4(1.0)); }

WindowPrimitive square(double x0, double y0, double side, DepthPlane depth) {
    WindowPrimitive w;
    w.polygon = {{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}};
    w.depth = depth;
    return w;
}

// The window point GL's matrices give (clip = P eye, divide, viewport), computed here apart
// from Viewport's "where on the near plane" form, with Projection::matrix() (scene/scene.h).
glm::dvec3 by_matrices(const Scene& s, glm::dvec4 eye) {
    const glm::dvec4 clip = s.projection.matrix() * eye;
    const glm::dvec3 ndc = glm::dvec3(clip) / clip.w;
    return {(ndc.x + 1) * 0.5 * s.width, (ndc.y + 1) * 0.5 * s.height, (ndc.z + 1) * 0.5};
}

} // namespace

TEST_CASE("viewport: known points of an orthographic view land on their pixels") {
    const Scene s = pixel_scene();
    const Viewport vp{s.projection, s.width, s.height};
    CHECK(vp({0, 0, -1, 1}) == glm::dvec3(0, 0, 0));         // near lower-left corner
    CHECK(vp({100, 100, -3, 1}) == glm::dvec3(100, 100, 1)); // far upper-right corner
    CHECK(vp({25, 75, -2, 1}) == glm::dvec3(25, 75, 0.5));   // halfway in depth
    CHECK(vp({50, 100, -4, 2}) == glm::dvec3(25, 50, 0.5));  // homogeneous: divided by w first
    const Viewport shifted{s.projection, s.width, s.height, {0.25, -0.5}};
    CHECK(shifted({25, 75, -2, 1}) == glm::dvec3(25.25, 74.5, 0.5)); // the jitter offset
}

TEST_CASE("viewport: a frustum's known points, and the matrices' values elsewhere") {
    // glFrustum(-1, 1, -1, 1, 1, 3) on 100 x 100: eye (1, 1, -2) projects onto the near plane
    // at (0.5, 0.5), pixel (75, 75); z_ndc = (f+n)/(f-n) + 2fn/((f-n) z_e) = 2 - 1.5 = 0.5, so
    // window z 0.75. The near plane is window z 0, the far one 1.
    Scene s = pixel_scene();
    s.projection = {Projection::Kind::Frustum, -1.0, 1.0, -1.0, 1.0, 1.0, 3.0};
    const Viewport vp{s.projection, s.width, s.height};
    const glm::dvec3 p = vp({1, 1, -2, 1});
    CHECK(p.x == Approx(75).margin(kEps));
    CHECK(p.y == Approx(75).margin(kEps));
    CHECK(p.z == Approx(0.75).margin(kEps));
    CHECK(vp({0, 0, -1, 1}).z == Approx(0).margin(kEps));
    CHECK(vp({0, 0, -3, 1}).z == Approx(1).margin(kEps));
    for (const glm::dvec4 eye : {glm::dvec4(0.3, -0.7, -1.5, 1), glm::dvec4(-2, 1.25, -2.9, 1),
                                 glm::dvec4(0.1, 0.2, -1.01, 1)}) {
        const glm::dvec3 a = vp(eye), b = by_matrices(s, eye);
        CHECK(a.x == Approx(b.x).margin(1e-10)); // the matrix path rounds a few more times
        CHECK(a.y == Approx(b.y).margin(1e-10));
        CHECK(a.z == Approx(b.z).margin(kEps));
    }
}

TEST_CASE("clip planes: near and far rows vanish on their planes, positive between") {
    const ClipPlanes ortho(pixel_scene().projection.matrix());
    CHECK(glm::dot(ortho.near_row, glm::dvec4(7, 9, -1, 1)) == 0);
    CHECK(glm::dot(ortho.far_row, glm::dvec4(7, 9, -3, 1)) == 0);
    CHECK(glm::dot(ortho.near_row, glm::dvec4(0, 0, -2, 1)) > 0);
    CHECK(glm::dot(ortho.far_row, glm::dvec4(0, 0, -2, 1)) > 0);
    CHECK(glm::dot(ortho.near_row, glm::dvec4(0, 0, 0, 1)) < 0); // in front of near
    CHECK(glm::dot(ortho.far_row, glm::dvec4(0, 0, -4, 1)) < 0); // beyond far
    const ClipPlanes frustum(Projection{Projection::Kind::Frustum, -1, 1, -1, 1, 1, 3}.matrix());
    CHECK(glm::dot(frustum.near_row, glm::dvec4(0.5, 0.5, -1, 1)) == Approx(0).margin(kEps));
    CHECK(glm::dot(frustum.far_row, glm::dvec4(2, -2, -3, 1)) == Approx(0).margin(kEps));
}

TEST_CASE("clip_segment: a segment through both planes keeps the part between them") {
    // (10, 20, 0) -> (50, 20, -4): z = -1 at a quarter of the way (x 20), -3 at three
    // quarters (x 40).
    const ClipPlanes planes(pixel_scene().projection.matrix());
    glm::dvec4 a(10, 20, 0, 1), b(50, 20, -4, 1);
    REQUIRE(clip_segment(a, b, planes.near_row));
    CHECK(a == glm::dvec4(20, 20, -1, 1));
    CHECK(b == glm::dvec4(50, 20, -4, 1)); // the inside end is left alone
    REQUIRE(clip_segment(a, b, planes.far_row));
    CHECK(a == glm::dvec4(20, 20, -1, 1));
    CHECK(b == glm::dvec4(40, 20, -3, 1));
    glm::dvec4 c(0, 0, -0.5, 1), d(9, 9, 0.5, 1); // wholly in front of near
    CHECK_FALSE(clip_segment(c, d, planes.near_row));
    glm::dvec4 e(1, 2, -1.5, 1), f(3, 4, -2.5, 1); // wholly inside: unchanged
    REQUIRE(clip_segment(e, f, planes.near_row));
    CHECK(e == glm::dvec4(1, 2, -1.5, 1));
    CHECK(f == glm::dvec4(3, 4, -2.5, 1));
}

TEST_CASE("clip_polygon: a triangle with one corner in front of the near plane") {
    // A (10, 10, 0) is in front of z = -1, B (50, 10, -2) and C (10, 50, -2) behind it: the
    // edges AB and CA cross z = -1 halfway, at (30, 10) and (10, 30). Sutherland-Hodgman from
    // A: the cut on AB, B, C, the cut on CA.
    const ClipPlanes planes(pixel_scene().projection.matrix());
    const EyePolygon tri = {{10, 10, 0, 1}, {50, 10, -2, 1}, {10, 50, -2, 1}};
    EyePolygon out;
    clip_polygon(tri, planes.near_row, out);
    const EyePolygon expected = {
        {30, 10, -1, 1}, {50, 10, -2, 1}, {10, 50, -2, 1}, {10, 30, -1, 1}};
    CHECK(out == expected);
    EyePolygon beyond; // the far plane at z = -3 cuts nothing of it
    clip_polygon(out, planes.far_row, beyond);
    CHECK(beyond == expected);
    const EyePolygon behind = {{0, 0, -4, 1}, {1, 0, -5, 1}, {0, 1, -4.5, 1}};
    clip_polygon(behind, planes.far_row, out);
    CHECK(out.empty());
}

TEST_CASE("to_window: a triangle cut by near and far has five vertices") {
    // A (10, 10, 0) is in front of z = -1, B (50, 10, -4) beyond z = -3, C (10, 50, -2)
    // between. Near cuts AB at a quarter (20, 10) and CA halfway (10, 30); far then cuts the
    // first cut-B at two thirds (40, 10) and BC halfway (30, 30): corner A and corner B each
    // become an edge: five vertices, the most exact arithmetic allows (WindowPolygon holds 6).
    Scene s = pixel_scene();
    s.primitives = {triangle({10, 10, 0}, {50, 10, -4}, {10, 50, -2})};
    const WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    const WindowPolygon& p = w.primitives[0].polygon;
    REQUIRE(p.size() == 5);
    for (const glm::dvec2 v : {glm::dvec2(20, 10), glm::dvec2(40, 10), glm::dvec2(30, 30),
                               glm::dvec2(10, 50), glm::dvec2(10, 30)})
        CHECK(std::count_if(p.begin(), p.end(),
                            [&](glm::dvec2 q) { return glm::length(q - v) < kEps; }) == 1);
    CHECK(signed_area(p) > 0);
    WindowPolygon full = p; // room for the sixth vertex rounding can make, and no more:
    full.push_back({0, 0}); // one more than the capacity is refused, not written past it
    REQUIRE(full.size() == WindowPolygon::kCapacity);
    const WindowPolygon six = full;
    CHECK_THROWS_AS(full.push_back({1, 1}), std::length_error);
    CHECK(full == six);
}

TEST_CASE("plane_through: the depth plane of three known vertices") {
    // z = 0.05 x + 0.01 y + 0.1 through (0, 0), (10, 0), (0, 20).
    const DepthPlane p = plane_through({{0, 0, 0.1}, {10, 0, 0.6}, {0, 20, 0.3}});
    CHECK(p.a == Approx(0.05).margin(kEps));
    CHECK(p.b == Approx(0.01).margin(kEps));
    CHECK(p.c == Approx(0.1).margin(kEps));
    CHECK(p.at(4, 5) == Approx(0.35).margin(kEps)); // a point it was not given
    // Collinear vertices span no area: the constant plane at their mean depth.
    const DepthPlane flat = plane_through({{0, 0, 0.2}, {1, 1, 0.4}, {2, 2, 0.6}});
    CHECK(flat.a == 0);
    CHECK(flat.b == 0);
    CHECK(flat.c == Approx(0.4).margin(kEps));
}

TEST_CASE("signed_area: counter-clockwise positive, both forms") {
    const std::vector<glm::dvec2> ccw = {{0, 0}, {4, 0}, {4, 3}};
    const std::vector<glm::dvec2> cw = {{0, 0}, {4, 3}, {4, 0}};
    CHECK(signed_area(ccw) == 6);
    CHECK(signed_area(cw) == -6);
    CHECK(signed_area(std::vector<glm::dvec3>{{0, 0, 9}, {4, 0, 9}, {4, 3, 9}}) == 6);
    CHECK(signed_area(std::vector<glm::dvec2>{{0, 0}, {1, 1}}) == 0); // under three vertices
    // Far from the origin the dvec2 form (relative to the first vertex) stays exact.
    const std::vector<glm::dvec2> far = {{1e9, 1e9}, {1e9 + 4, 1e9}, {1e9 + 4, 1e9 + 3}};
    CHECK(signed_area(far) == 6);
}

TEST_CASE("to_window: a triangle crossing the near plane becomes the clipped quadrilateral") {
    // The clip_polygon case through the whole transform: window polygon (30, 10), (50, 10),
    // (10, 50), (10, 30), area 800 - 200 = 600, counter-clockwise; depth over it
    // z_w = (-z_e - 1) / 2 with z_e = -(x - 10) / 20 - (y - 10) / 20, so z_w = (x + y) / 40 - 1.
    Scene s = pixel_scene();
    s.primitives = {triangle({10, 10, 0}, {10, 50, -2}, {50, 10, -2})}; // clockwise as given
    const WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    const WindowPrimitive& p = w.primitives[0];
    CHECK(p.shape == WindowPrimitive::Shape::Polygon);
    REQUIRE(p.polygon.size() == 4);
    CHECK(signed_area(p.polygon) == 600); // made counter-clockwise
    for (const glm::dvec2 v :
         {glm::dvec2(30, 10), glm::dvec2(50, 10), glm::dvec2(10, 50), glm::dvec2(10, 30)})
        CHECK(std::count(p.polygon.begin(), p.polygon.end(), v) == 1);
    CHECK(p.depth.a == Approx(1.0 / 40).margin(kEps));
    CHECK(p.depth.b == Approx(1.0 / 40).margin(kEps));
    CHECK(p.depth.c == Approx(-1).margin(kEps));
    CHECK(p.depth.at(30, 10) == Approx(0).margin(kEps)); // on the near plane
    CHECK(p.source == 0);
}

TEST_CASE("to_window: what lies wholly outside near..far is dropped, the rest keep order") {
    Scene s = pixel_scene();
    s.primitives = {triangle({0, 0, -4}, {9, 0, -4}, {0, 9, -5}), // beyond far
                    point({5, 5, 0}, 3),                          // centre in front of near
                    point({5, 6, -2}, 3),                         // the one kept
                    line({0, 0, -0.5}, {9, 9, 0.5}, 1),           // in front of near
                    line({1, 1, -2}, {1, 1, -2.5}, 1)};           // zero length in the window
    const WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    const WindowPrimitive& p = w.primitives[0];
    CHECK(p.source == 2);
    CHECK(p.shape == WindowPrimitive::Shape::Disc);
    CHECK(p.center == glm::dvec2(5, 6));
    CHECK(p.radius == 1.5);
    CHECK(p.depth.c == 0.5);
    CHECK(p.depth.a == 0);
    CHECK(p.depth.b == 0);
}

TEST_CASE("to_window: a line through near and far, with each cap") {
    // The clip_segment case: window segment (20, 20) - (40, 20), depth 0 -> 1 along it, so the
    // plane z = (x - 20) / 20: a = 0.05, b = 0, c = -1. Width 2: one pixel on each side.
    Scene s = pixel_scene();
    s.primitives = {line({10, 20, 0}, {50, 20, -4}, 2, LineCap::Butt)};
    WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    const WindowPrimitive butt = w.primitives[0];
    CHECK(butt.segment_a == glm::dvec2(20, 20));
    CHECK(butt.segment_b == glm::dvec2(40, 20));
    CHECK(butt.line_width == 2);
    CHECK(butt.polygon == WindowPolygon{{20, 19}, {40, 19}, {40, 21}, {20, 21}});
    CHECK(butt.depth.a == 0.05);
    CHECK(butt.depth.b == 0);
    CHECK(butt.depth.at(20, 20) == Approx(0).margin(kEps));
    CHECK(butt.depth.at(40, 20) == Approx(1).margin(kEps));

    s.primitives[0].caps = LineCap::Square; // half the width longer at each clipped end
    w = to_window(s);
    REQUIRE(w.primitives.size() == 1);
    CHECK(w.primitives[0].polygon == WindowPolygon{{19, 19}, {41, 19}, {41, 21}, {19, 21}});

    s.primitives[0].caps = LineCap::Round; // the rectangle, then a disc on each clipped end
    w = to_window(s);
    REQUIRE(w.primitives.size() == 3);
    CHECK(w.primitives[0].polygon == butt.polygon);
    CHECK_FALSE(w.primitives[0].continues);
    for (int k : {1, 2}) {
        const WindowPrimitive& d = w.primitives[std::size_t(k)];
        CHECK(d.shape == WindowPrimitive::Shape::Disc);
        CHECK(d.continues);
        CHECK(d.source == 0);
        CHECK(d.radius == 1);
        CHECK(d.center == (k == 1 ? glm::dvec2(20, 20) : glm::dvec2(40, 20)));
        CHECK(d.depth.c == Approx(k == 1 ? 0.0 : 1.0).margin(kEps));
    }
    CHECK_THROWS_AS(refuse_parts(w, "a model"), Unavailable);
}

TEST_CASE("to_window: offset, time and thread count") {
    Scene s = pixel_scene();
    Primitive moving = triangle({10, 10, -2}, {20, 10, -2}, {10, 20, -2});
    moving.motion_translate = {8, -4, 0};
    s.primitives = {moving};
    const WindowScene w = to_window(s, {0.5, 0.25}, 0.5);
    REQUIRE(w.primitives.size() == 1);
    // Half the translation (4, -2), then the offset.
    CHECK(std::count(w.primitives[0].polygon.begin(), w.primitives[0].polygon.end(),
                     glm::dvec2(14.5, 8.25)) == 1);
    // Many primitives (several of to_window's chunks): the same result on 1 and 4 threads.
    s.primitives.clear();
    for (int k = 0; k < 1000; ++k) {
        const double x = k % 97, y = (k * 7) % 89;
        s.primitives.push_back(k % 3 == 0 ? triangle({x, y, -1.5}, {x + 3, y, -2}, {x, y + 2, 0})
                               : k % 3 == 1
                                   ? line({x, y, -2}, {x + 5, y + 1, -2}, 1.5, LineCap::Round)
                                   : point({x, y, -1 - (k % 5) * 0.5}, 2));
    }
    const WindowScene one = to_window(s, {0, 0}, 0, 1), four = to_window(s, {0, 0}, 0, 4);
    REQUIRE(one.primitives.size() == four.primitives.size());
    for (std::size_t k = 0; k < one.primitives.size(); ++k) {
        CHECK(one.primitives[k].source == four.primitives[k].source);
        CHECK(one.primitives[k].polygon == four.primitives[k].polygon);
        CHECK(one.primitives[k].center == four.primitives[k].center);
    }
}

TEST_CASE("bounds_of and clamp_index") {
    const Bounds b = bounds_of(square(2, 3, 4, {}));
    CHECK((b.xmin == 2 && b.xmax == 6 && b.ymin == 3 && b.ymax == 7));
    WindowPrimitive d;
    d.shape = WindowPrimitive::Shape::Disc;
    d.center = {10, 20};
    d.radius = 2.5;
    const Bounds db = bounds_of(d);
    CHECK((db.xmin == 7.5 && db.xmax == 12.5 && db.ymin == 17.5 && db.ymax == 22.5));
    CHECK(clamp_index(3.7, 0, 9) == 3);
    CHECK(clamp_index(-1e300, 0, 9) == 0);
    CHECK(clamp_index(1e300, 0, 9) == 9);
    CHECK(clamp_index(NAN, 0, 9) == 0);
}

TEST_CASE("front_to_back_order: a hand-made window scene with a known answer") {
    // A (index 0) at depth 0.5 and B (1) at 0.2 overlap on [5, 10]^2: B is nearer, so B
    // before A. C (2) overlaps nothing. Kahn's sort takes the smallest ready index first: B
    // and C are ready, B goes, then A (now ready) before C.
    WindowScene s;
    s.width = s.height = 64;
    s.depth_test = true;
    s.primitives = {square(0, 0, 10, {0, 0, 0.5}), square(5, 5, 10, {0, 0, 0.2}),
                    square(30, 30, 10, {0, 0, 0.8})};
    for (std::size_t k = 0; k < 3; ++k)
        s.primitives[k].source = k;
    DepthOrder d = front_to_back_order(s);
    CHECK(d.front_to_back == std::vector<std::size_t>{1, 0, 2});
    CHECK(d.overlapping_pairs == 1);
    CHECK(d.interpenetrating_pairs == 0);

    // Touching along an edge is no overlap: C moved to share A's right edge adds no pair.
    s.primitives[2] = square(10, 0, 4, {0, 0, 0.9});
    CHECK(front_to_back_order(s).overlapping_pairs == 1);

    // Painter's order: the later in front, whatever the depths.
    s.depth_test = false;
    CHECK(front_to_back_order(s).front_to_back == std::vector<std::size_t>{2, 1, 0});

    // Planes that cross inside the overlap: ordered at the overlap's centroid, and counted.
    // A: z = 0.1 + 0.01 x over [0, 10]^2 (0.1..0.2); B: 0.14 over the same square. At the
    // overlap's centroid (5, 5) A is at 0.15, behind B: B first.
    WindowScene x;
    x.width = x.height = 64;
    x.depth_test = true;
    x.primitives = {square(0, 0, 10, {0.01, 0, 0.1}), square(0, 0, 10, {0, 0, 0.14})};
    d = front_to_back_order(x);
    CHECK(d.interpenetrating_pairs == 1);
    CHECK(d.front_to_back == std::vector<std::size_t>{1, 0});
}

TEST_CASE("front_to_back_order: four bars in a ring, sortable and cyclic") {
    // A square ring of four bars 4 px wide, 30 px long: 0 bottom (y 0..4), 1 right (x 26..30),
    // 2 top (y 26..30), 3 left (x 0..4); each overlaps the next in a 4 x 4 corner.
    //   0: z = 0.9 - 0.02 x: 0.82..0.9 in the bottom-left corner, 0.3..0.38 in the bottom-right
    //   1: z = 0.5
    //   2: z = 0.1 + 0.02 x: 0.1..0.18 top-left, 0.62..0.7 top-right
    // so 0 is in front of 1 (bottom-right), 1 in front of 2 (top-right).
    WindowScene s;
    s.width = s.height = 64;
    s.depth_test = true;
    auto bar = [](double x0, double y0, double x1, double y1, DepthPlane z) {
        WindowPrimitive w;
        w.polygon = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
        w.depth = z;
        return w;
    };
    s.primitives = {bar(0, 0, 30, 4, {-0.02, 0, 0.9}), bar(26, 0, 30, 30, {0, 0, 0.5}),
                    bar(0, 26, 30, 30, {0.02, 0, 0.1}), bar(0, 0, 4, 30, {0, 0, 0.95})};
    for (std::size_t k = 0; k < s.primitives.size(); ++k)
        s.primitives[k].source = k;
    // 3 at 0.95 is behind 0 (bottom-left) and 2 (top-left): 0 before 1 before 2 before 3, and
    // 0 before 3.
    DepthOrder d = front_to_back_order(s);
    CHECK(d.front_to_back == std::vector<std::size_t>{0, 1, 2, 3});
    CHECK(d.overlapping_pairs == 4);
    // 3 at 0.5: in front of 0 (0.82..0.9) and behind 2 (0.1..0.18): 0 over 1 over 2 over 3
    // over 0, no order exists.
    s.primitives[3].depth = {0, 0, 0.5};
    CHECK_THROWS_AS(front_to_back_order(s), BadInput);
    CHECK_THROWS_WITH(front_to_back_order(s), Catch::Contains("cyclic overlap"));
}

TEST_CASE("to_window then front_to_back_order: depth-tested triangles in a frustum") {
    // glFrustum(-1, 1, -1, 1, 1, 10): a vertex (x k, y k, -k) lands where (x, y, -1) does, so
    // triangles 0, 1 (the same window triangle) and 2 (shifted by 0.1) overlap, at eye depths
    // 2.5, 1.5 and 2; triangle 3 sits alone in the upper-right corner. Nearest first where they
    // overlap: 1 before 2 before 0. Kahn takes the smallest ready index: 1 (3 is ready too),
    // then 2, then 0, then 3.
    Scene s;
    s.width = s.height = 64;
    s.depth_test = true;
    s.projection = {Projection::Kind::Frustum, -1, 1, -1, 1, 1, 10};
    auto at_depth = [](double k, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
        return triangle({a.x * k, a.y * k, -k}, {b.x * k, b.y * k, -k}, {c.x * k, c.y * k, -k});
    };
    const glm::dvec2 a(-0.5, -0.5), b(0.5, -0.5), c(0, 0.5), dx(0.1, 0);
    s.primitives = {at_depth(2.5, a, b, c), at_depth(1.5, a, b, c),
                    at_depth(2, a + dx, b + dx, c + dx),
                    at_depth(1.2, {0.8, 0.8}, {0.9, 0.8}, {0.9, 0.9})};
    const WindowScene w = to_window(s);
    REQUIRE(w.primitives.size() == 4);
    const DepthOrder d = front_to_back_order(w);
    CHECK(d.front_to_back == std::vector<std::size_t>{1, 2, 0, 3});
    CHECK(d.overlapping_pairs == 3);
    CHECK(d.interpenetrating_pairs == 0);
}
