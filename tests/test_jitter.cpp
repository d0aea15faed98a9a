// The book's pixel-to-eye jitter conversion (scene/jitter.h): a requested window-space shift must
// move every projected point by exactly that many pixels, per axis, for ortho and frustum views,
// non-square windows and non-unit extents, at every depth.
#include "scene/jitter.h"

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>

using namespace aa;

namespace {

glm::dvec2 to_window(const glm::dmat4& m, glm::dvec3 p, int w, int h) {
    glm::dvec4 c = m * glm::dvec4(p, 1.0);
    return {(c.x / c.w + 1.0) * 0.5 * w, (c.y / c.w + 1.0) * 0.5 * h};
}

void check_shift(const Projection& proj, int w, int h, glm::dvec2 shift,
                 std::initializer_list<glm::dvec3> points) {
    const Projection j = jittered_projection(proj, shift, w, h);
    for (const glm::dvec3& p : points) {
        glm::dvec2 moved = to_window(j.matrix(), p, w, h) - to_window(proj.matrix(), p, w, h);
        // Tolerance: double rounding of a few matrix products on coordinates of size ~1e3 px.
        CHECK(moved.x == Approx(shift.x).margin(1e-9));
        CHECK(moved.y == Approx(shift.y).margin(1e-9));
    }
}

} // namespace

TEST_CASE("ortho jitter moves the image by the requested pixels on each axis") {
    // Non-square window, non-unit and unequal extents: a conversion that used one viewport
    // dimension for both axes (accanti.c) moves y by 300/200 of the request here.
    Projection p{Projection::Kind::Ortho, -3.0, 5.0, 1.0, 2.5, -1.0, 1.0};
    check_shift(p, 300, 200, {0.375, -0.125}, {{0, 1.5, 0}, {4.9, 2.4, 0.5}, {-2.5, 1.1, -0.9}});
    check_shift(p, 300, 200, {-0.5, 0.5}, {{1, 2, 0}});
}

TEST_CASE("frustum jitter moves points at every depth by the same pixels") {
    // Off-centre, non-square frustum; points from the near plane to far away.
    Projection p{Projection::Kind::Frustum, -0.6, 0.4, -0.3, 0.45, 1.0, 100.0};
    check_shift(p, 192, 128, {0.25, 0.4375},
                {{0, 0, -1.0}, {0.2, -0.1, -3.0}, {-5, 3, -50.0}, {20, 10, -99.0}});
}

TEST_CASE("a jitter that swapped x and y would be caught") {
    // Guard for the test itself: with dx != dy the axes must not be interchangeable.
    Projection p{Projection::Kind::Frustum, -1, 1, -1, 1, 1, 10};
    const Projection j = jittered_projection(p, {0.25, -0.25}, 100, 100);
    glm::dvec2 moved =
        to_window(j.matrix(), {0, 0, -5}, 100, 100) - to_window(p.matrix(), {0, 0, -5}, 100, 100);
    CHECK(moved.x > 0);
    CHECK(moved.y < 0);
}

TEST_CASE("sample position maps to the shift that brings it to the pixel centre") {
    CHECK(shift_for_sample_position({0.5, 0.5}) == glm::dvec2(0.0));
    CHECK(shift_for_sample_position({0.125, 0.875}) == glm::dvec2(0.375, -0.375));
}
