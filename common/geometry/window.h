// Object space -> window space, as GL's fixed pipeline orders it, in double precision: the
// geometry both sides of every comparison need. The GL side uses it for what it must place
// exactly where the reference integrates (the brush quads around a line's clipped window
// segment, the front-to-back sort); the reference (common/reference/) integrates its output.
// No GL and no image here, and nothing of the reference: tests/test_geometry.cpp checks it on
// its own against hand-computed values, so a bug in it cannot hide behind the two sides
// agreeing.
#pragma once

#include "core/huge_pages.h"
#include "scene/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <glm/glm.hpp>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace aa::geom {

// ---- Window-space primitives --------------------------------------------------------------

// Window depth over the plane of a primitive: z = a x + b y + c (window x, y in pixels, z in
// [0, 1] as the depth buffer sees it). Affine in window space because perspective division
// keeps planes planar.
struct DepthPlane {
    double a = 0, b = 0, c = 0;
    double at(double x, double y) const { return a * x + b * y + c; }
};

// Depth differences up to this count as ties (the earlier primitive wins, as GL_LESS lets it):
// primitives in one plane get depth planes that differ by rounding (~1e-16 relative), which
// must not decide who shows. A depth buffer resolves 2^-24 ~ 6e-8 at best.
inline constexpr double kDepthTie = 1e-12;

// A window polygon's vertices, held inside the primitive. A line's rectangle has 4. A triangle
// clipped by near and far has at most 5 in exact arithmetic (a plane crosses a convex polygon
// twice at most, one vertex more), and at most 6 whatever the rounding: clip_polygon keeps
// the vertices on the inside and adds one per change of side along the outline; a triangle
// changes side 0 or 2 times (at most 4 vertices after near), a quadrilateral 0, 2 or 4 (4
// changes leave 2 inside: 6). Inline, a primitive is one block of memory: a renderer reading it
// takes one cache miss, not two, and converting 1M triangles makes no allocations (a vertex
// vector each would come, on a second thread, from a fresh malloc arena whose page faults
// keep the conversion from scaling) and freeing them costs nothing.
class WindowPolygon {
  public:
    static constexpr std::size_t kCapacity = 6;

    WindowPolygon() = default;
    WindowPolygon(std::initializer_list<glm::dvec2> v) : WindowPolygon(std::span(v)) {}
    explicit WindowPolygon(std::span<const glm::dvec2> v) {
        for (const glm::dvec2& p : v)
            push_back(p);
    }

    std::size_t size() const { return n_; }
    bool empty() const { return n_ == 0; }
    const glm::dvec2* data() const { return v_.data(); }
    const glm::dvec2* begin() const { return v_.data(); }
    const glm::dvec2* end() const { return v_.data() + n_; }
    glm::dvec2* begin() { return v_.data(); }
    glm::dvec2* end() { return v_.data() + n_; }
    const glm::dvec2& operator[](std::size_t k) const { return v_[k]; }
    glm::dvec2& operator[](std::size_t k) { return v_[k]; }
    operator std::span<const glm::dvec2>() const { return {v_.data(), n_}; }

    void clear() { n_ = 0; }
    void push_back(const glm::dvec2& p) {
        if (n_ == kCapacity)
            throw std::length_error("WindowPolygon: more than " + std::to_string(kCapacity) +
                                    " vertices");
        v_[n_++] = p;
    }

    friend bool operator==(const WindowPolygon& a, const WindowPolygon& b) {
        return std::equal(a.begin(), a.end(), b.begin(), b.end());
    }

  private:
    std::array<glm::dvec2, kCapacity> v_{};
    std::size_t n_ = 0;
};

// A primitive after transformation, clipping, division and viewport: a convex polygon
// (triangles, and the rectangles of wide lines) or a disc (points). A line with round caps is
// three parts: its butt rectangle, then the discs of diameter width at its two ends, each a
// WindowPrimitive of the same source with `continues` set.
struct WindowPrimitive {
    enum class Shape { Polygon, Disc };
    Shape shape = Shape::Polygon;
    WindowPolygon polygon;           // convex, counter-clockwise (y up); may be degenerate
    glm::dvec2 center{0.0};          // disc centre
    double radius = 0.0;             // disc radius (half the point size)
    DepthPlane depth;
    glm::dvec4 color{1.0};
    std::size_t source = 0; // index into Scene::primitives
    bool continues = false; // another part of the previous primitive (same source): the
                            // primitive is the union of its parts
    // Lines (every part): the clipped window segment, without caps, and the line's width.
    glm::dvec2 segment_a{0.0}, segment_b{0.0};
    double line_width = 0.0;
};

// to_window's output array. Its resize() constructs nothing (ConstructLaterAllocator), so that
// each slot is first written, page faults and all, by the thread that converts its primitive.
using WindowPrimitives = std::vector<WindowPrimitive, ConstructLaterAllocator<WindowPrimitive>>;

struct WindowScene {
    int width = 0, height = 0;
    glm::dvec4 background{0.0, 0.0, 0.0, 1.0};
    bool depth_test = false;
    // Painter's order (a clipped-away one is absent). resize() and emplace_back() with no
    // argument construct nothing here (WindowPrimitives): add whole primitives.
    WindowPrimitives primitives;
};

// Model-view, projection (glOrtho/glFrustum meaning), clipping against the near and far planes
// in homogeneous clip space, perspective division and the viewport transform to
// [0, width] x [0, height] (y up), window z in [0, 1]. `offset_px` is added to every window
// position afterwards (a jittered projection); `time` in [0, 1] moves each vertex to
// Primitive::at_time(v, time) in object space (its rotation, then its translation).
//   triangles -> the clipped convex polygon (counter-clockwise; zero-area ones kept)
//   lines     -> the clipped segment's width-wide rectangle; zero length -> dropped. Square
//                caps lengthen it by width/2 at each end; round caps add two discs (radius
//                width/2, centred on the window endpoints, depth the line's there) as
//                `continues` parts. Clipping at near/far cuts the segment first: the caps sit
//                on the clipped ends, as GL's would.
//   points    -> the size-wide disc; dropped when the centre lies outside near..far
// `threads` as parallel_for's (1: the calling thread only; 0: all cores); the result is the
// same for any count.
WindowScene to_window(const Scene& scene, glm::dvec2 offset_px = {0.0, 0.0}, double time = 0.0,
                      int threads = 1);

// ---- The steps of to_window, for the tests and for callers that need one ----------------

// GL clips against -w <= z <= w in clip space (near and far). Clip coordinates are linear in
// eye coordinates, so the same cut is made in eye space, where the vertices keep the precision
// they came with: a point v is inside a plane when row . v >= 0.
struct ClipPlanes {
    glm::dvec4 near_row, far_row;
    explicit ClipPlanes(const glm::dmat4& projection); // Projection::matrix()
};

using EyePolygon = std::vector<glm::dvec4>; // homogeneous eye coordinates

// One Sutherland-Hodgman step: out = the part of `in` with row . v >= 0 (each cut point on the
// edge it cuts, from the edge's first vertex).
void clip_polygon(const EyePolygon& in, const glm::dvec4& row, EyePolygon& out);

// Clips the segment a-b to row . v >= 0; false if nothing is left (both ends outside).
bool clip_segment(glm::dvec4& a, glm::dvec4& b, const glm::dvec4& row);

// Eye space -> window space: glOrtho/glFrustum, perspective division and the viewport, written
// as "where on the near plane, relative to left/bottom, in pixels": x_w = (x_near - left) *
// W / (right - left). Same value as the matrices give, but a scene whose eye units are pixels
// maps exactly, and a far-offset view volume (left = 1e7) loses nothing to cancellation.
// z: 0 on the near plane, 1 on the far one (glDepthRange(0, 1)).
struct Viewport {
    Projection proj;
    int width, height;
    glm::dvec2 offset{0.0}; // added to x and y afterwards

    glm::dvec3 operator()(const glm::dvec4& eye_h) const;
};

// Signed area, positive for counter-clockwise (y up). The dvec2 form sums relative to the
// first vertex (small products for far-away polygons) and gives 0 under three vertices.
double signed_area(const std::vector<glm::dvec3>& poly);
double signed_area(std::span<const glm::dvec2> poly);

// The depth plane through coplanar window vertices (x, y, z), from the triple spanning the
// largest area (the best-conditioned one); a constant plane at the mean z when they span none.
DepthPlane plane_through(const std::vector<glm::dvec3>& poly);

// Axis-aligned bounds of a window primitive (a disc's bounding square).
struct Bounds {
    double xmin, xmax, ymin, ymax;
};
inline Bounds bounds_of(const WindowPrimitive& p) {
    if (p.shape == WindowPrimitive::Shape::Disc)
        return {p.center.x - p.radius, p.center.x + p.radius, p.center.y - p.radius,
                p.center.y + p.radius};
    Bounds b{INFINITY, -INFINITY, INFINITY, -INFINITY};
    for (const auto& v : p.polygon) {
        b.xmin = std::min(b.xmin, v.x);
        b.xmax = std::max(b.xmax, v.x);
        b.ymin = std::min(b.ymin, v.y);
        b.ymax = std::max(b.ymax, v.y);
    }
    return b;
}

// A double pixel coordinate as an int index, clamped to [lo, hi] first (coordinates of huge or
// nearly degenerate primitives can be far outside int range).
inline int clamp_index(double v, int lo, int hi) {
    if (!(v >= lo)) return lo; // also catches NaN
    if (v > hi) return hi;
    return static_cast<int>(v);
}

// For models that treat each window primitive as one shape of its own (the saturate blend of
// each primitive's own area, the front-to-back sort): a round-capped line is a union of parts
// (WindowPrimitive::continues), which such a model would blend or sort apart, double-counting
// where the parts overlap. Throws Unavailable naming the model and the line.
void refuse_parts(const WindowScene& scene, const char* model);

} // namespace aa::geom
